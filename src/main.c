/* main.c: jakabridged, placeholder until the bridge lands. */
#include <stdio.h>

int
main(void)
{
	fprintf(stderr, "jakabridged: not built yet\n");
	return 1;
}
