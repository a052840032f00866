/* mbap.c: MBAP framing and PDU checks, no I/O. */
#include <string.h>

#include "mbap.h"
#include "regmap.h"

static uint16_t
be16(const uint8_t *p)
{
	return (uint16_t)(p[0] << 8 | p[1]);
}

enum mbap_status
mbap_frame(const uint8_t *buf, size_t len, size_t *adu_len, const char **why)
{
	uint16_t plen;

	if (len < MBAP_HEADER_LEN)
		return MBAP_NEED_MORE;
	if (be16(buf + 2) != 0) {
		*why = "protocol identifier is not 0 (not Modbus TCP)";
		return MBAP_BAD;
	}
	plen = be16(buf + 4);
	/* The length counts the unit id and the PDU: 1 + 1..253. */
	if (plen < 2 || plen > 254) {
		*why = "MBAP length outside 2..254";
		return MBAP_BAD;
	}
	*adu_len = 6u + plen;
	return len >= *adu_len ? MBAP_ADU : MBAP_NEED_MORE;
}

bool
mbap_fc_supported(uint8_t fc)
{
	switch (fc) {
	case 0x01: /* read coils */
	case 0x02: /* read discrete inputs */
	case 0x03: /* read holding registers */
	case 0x04: /* read input registers */
	case 0x05: /* write single coil */
	case 0x06: /* write single register */
	case 0x0F: /* write multiple coils */
	case 0x10: /* write multiple registers */
	case 0x11: /* report server id */
	case 0x16: /* mask write register */
	case 0x17: /* read/write multiple registers */
	case MBAP_FC_DEVICE_ID: /* read device identification (MEI 14) */
		return true;
	default:
		return false;
	}
}

int
mbap_parse(const uint8_t *adu, size_t len, struct mb_request *r)
{
	const uint8_t *pdu = adu + MBAP_HEADER_LEN;
	size_t plen = len - MBAP_HEADER_LEN;	/* PDU bytes, >= 1 */
	unsigned bc;

	memset(r, 0, sizeof(*r));
	r->tid = be16(adu);
	r->unit = adu[6];
	r->fc = pdu[0];
	if (!mbap_fc_supported(r->fc))
		return MBEX_ILLEGAL_FUNCTION;
	/* Known before any length check: a read-only client's write gets
	   01 even when the PDU is also malformed. */
	r->write = r->fc == 0x05 || r->fc == 0x06 || r->fc == 0x0F ||
	    r->fc == 0x10 || r->fc == 0x16 || r->fc == 0x17;
	if (r->fc == 0x11)
		return plen == 1 ? 0 : MBEX_ILLEGAL_VALUE;
	/* FC 43: only MEI 14 (device identification); CANopen (13) and
	   others are not served. Then code 1..4 and an object id. */
	if (r->fc == MBAP_FC_DEVICE_ID) {
		if (plen < 2 || pdu[1] != MBAP_MEI_DEVICE_ID)
			return MBEX_ILLEGAL_FUNCTION;
		if (plen != 4 || pdu[2] < 1 || pdu[2] > 4)
			return MBEX_ILLEGAL_VALUE;
		return 0;
	}
	if (plen < 5)
		return MBEX_ILLEGAL_VALUE;
	r->addr = be16(pdu + 1);
	r->qty = be16(pdu + 3);
	switch (r->fc) {
	case 0x01:
	case 0x02:
		r->read = true;
		r->table = r->fc == 0x01 ? MT_COIL : MT_DISCRETE;
		if (plen != 5 || r->qty < 1 || r->qty > 2000)
			return MBEX_ILLEGAL_VALUE;
		return 0;
	case 0x03:
	case 0x04:
		r->read = true;
		r->table = r->fc == 0x03 ? MT_HOLDING : MT_INPUT;
		if (plen != 5 || r->qty < 1 || r->qty > 125)
			return MBEX_ILLEGAL_VALUE;
		return 0;
	case 0x05:
		r->write = true;
		r->table = MT_COIL;
		r->values = pdu + 3;
		r->values_len = 2;
		/* The value field, not a quantity. */
		if (plen != 5 || (r->qty != 0x0000 && r->qty != 0xFF00))
			return MBEX_ILLEGAL_VALUE;
		r->qty = 1;
		return 0;
	case 0x06:
		r->write = true;
		r->table = MT_HOLDING;
		r->values = pdu + 3;
		r->values_len = 2;
		r->qty = 1;
		return plen == 5 ? 0 : MBEX_ILLEGAL_VALUE;
	case 0x0F:
	case 0x10:
		r->write = true;
		r->table = r->fc == 0x0F ? MT_COIL : MT_HOLDING;
		if (plen < 6)
			return MBEX_ILLEGAL_VALUE;
		bc = pdu[5];
		if (r->fc == 0x0F) {
			if (r->qty < 1 || r->qty > 1968 ||
			    bc != (r->qty + 7u) / 8u)
				return MBEX_ILLEGAL_VALUE;
		} else if (r->qty < 1 || r->qty > 123 || bc != 2u * r->qty)
			return MBEX_ILLEGAL_VALUE;
		if (plen != 6u + bc)
			return MBEX_ILLEGAL_VALUE;
		r->values = pdu + 6;
		r->values_len = bc;
		return 0;
	case 0x16:
		r->write = true;
		r->table = MT_HOLDING;
		r->qty = 1;
		r->values = pdu + 3;
		r->values_len = 4;
		return plen == 7 ? 0 : MBEX_ILLEGAL_VALUE;
	case 0x17:
		r->read = r->write = true;
		r->table = MT_HOLDING;
		if (plen < 10)
			return MBEX_ILLEGAL_VALUE;
		r->waddr = be16(pdu + 5);
		r->wqty = be16(pdu + 7);
		bc = pdu[9];
		if (r->qty < 1 || r->qty > 125 || r->wqty < 1 || r->wqty > 121 ||
		    bc != 2u * r->wqty || plen != 10u + bc)
			return MBEX_ILLEGAL_VALUE;
		r->values = pdu + 10;
		r->values_len = bc;
		return 0;
	}
	return MBEX_ILLEGAL_FUNCTION;
}
