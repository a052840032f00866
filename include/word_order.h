/* word_order.h: how a 32-bit value is laid over two 16-bit registers. */
#ifndef JB_WORD_ORDER_H
#define JB_WORD_ORDER_H

/* A = the most significant byte (modbus.float_word_order). */
enum word_order {
	WO_ABCD,	/* big-endian words and bytes (Modbus default) */
	WO_CDAB,	/* low word first */
	WO_BADC,	/* bytes swapped in each word */
	WO_DCBA,	/* fully little-endian */
};

#endif
