/* mbap.c: MBAP framing and PDU checks, no I/O. */
#include <string.h>

#include <modbus.h>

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
	case MODBUS_FC_READ_COILS:
	case MODBUS_FC_READ_DISCRETE_INPUTS:
	case MODBUS_FC_READ_HOLDING_REGISTERS:
	case MODBUS_FC_READ_INPUT_REGISTERS:
	case MODBUS_FC_WRITE_SINGLE_COIL:
	case MODBUS_FC_WRITE_SINGLE_REGISTER:
	case MODBUS_FC_WRITE_MULTIPLE_COILS:
	case MODBUS_FC_WRITE_MULTIPLE_REGISTERS:
	case MODBUS_FC_REPORT_SLAVE_ID:
	case MODBUS_FC_MASK_WRITE_REGISTER:
	case MODBUS_FC_WRITE_AND_READ_REGISTERS:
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
	switch (r->fc) {
	case MODBUS_FC_WRITE_SINGLE_COIL:
	case MODBUS_FC_WRITE_SINGLE_REGISTER:
	case MODBUS_FC_WRITE_MULTIPLE_COILS:
	case MODBUS_FC_WRITE_MULTIPLE_REGISTERS:
	case MODBUS_FC_MASK_WRITE_REGISTER:
	case MODBUS_FC_WRITE_AND_READ_REGISTERS:
		r->write = true;
		break;
	}
	if (r->fc == MODBUS_FC_REPORT_SLAVE_ID)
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
	case MODBUS_FC_READ_COILS:
	case MODBUS_FC_READ_DISCRETE_INPUTS:
		r->read = true;
		r->table = r->fc == MODBUS_FC_READ_COILS ? MT_COIL : MT_DISCRETE;
		if (plen != 5 || r->qty < 1 || r->qty > MODBUS_MAX_READ_BITS)
			return MBEX_ILLEGAL_VALUE;
		return 0;
	case MODBUS_FC_READ_HOLDING_REGISTERS:
	case MODBUS_FC_READ_INPUT_REGISTERS:
		r->read = true;
		r->table = r->fc == MODBUS_FC_READ_HOLDING_REGISTERS ? MT_HOLDING : MT_INPUT;
		if (plen != 5 || r->qty < 1 || r->qty > MODBUS_MAX_READ_REGISTERS)
			return MBEX_ILLEGAL_VALUE;
		return 0;
	case MODBUS_FC_WRITE_SINGLE_COIL:
		r->write = true;
		r->table = MT_COIL;
		r->values = pdu + 3;
		r->values_len = 2;
		/* The value field, not a quantity. */
		if (plen != 5 || (r->qty != 0x0000 && r->qty != 0xFF00))
			return MBEX_ILLEGAL_VALUE;
		r->qty = 1;
		return 0;
	case MODBUS_FC_WRITE_SINGLE_REGISTER:
		r->write = true;
		r->table = MT_HOLDING;
		r->values = pdu + 3;
		r->values_len = 2;
		r->qty = 1;
		return plen == 5 ? 0 : MBEX_ILLEGAL_VALUE;
	case MODBUS_FC_WRITE_MULTIPLE_COILS:
	case MODBUS_FC_WRITE_MULTIPLE_REGISTERS:
		r->write = true;
		r->table = r->fc == MODBUS_FC_WRITE_MULTIPLE_COILS ? MT_COIL : MT_HOLDING;
		if (plen < 6)
			return MBEX_ILLEGAL_VALUE;
		bc = pdu[5];
		if (r->fc == MODBUS_FC_WRITE_MULTIPLE_COILS) {
			if (r->qty < 1 || r->qty > MODBUS_MAX_WRITE_BITS ||
			    bc != (r->qty + 7u) / 8u)
				return MBEX_ILLEGAL_VALUE;
		} else if (r->qty < 1 || r->qty > MODBUS_MAX_WRITE_REGISTERS ||
		    bc != 2u * r->qty)
			return MBEX_ILLEGAL_VALUE;
		if (plen != 6u + bc)
			return MBEX_ILLEGAL_VALUE;
		r->values = pdu + 6;
		r->values_len = bc;
		return 0;
	case MODBUS_FC_MASK_WRITE_REGISTER:
		r->write = true;
		r->table = MT_HOLDING;
		r->qty = 1;
		r->values = pdu + 3;
		r->values_len = 4;
		return plen == 7 ? 0 : MBEX_ILLEGAL_VALUE;
	case MODBUS_FC_WRITE_AND_READ_REGISTERS:
		r->read = r->write = true;
		r->table = MT_HOLDING;
		if (plen < 10)
			return MBEX_ILLEGAL_VALUE;
		r->waddr = be16(pdu + 5);
		r->wqty = be16(pdu + 7);
		bc = pdu[9];
		if (r->qty < 1 || r->qty > MODBUS_MAX_WR_READ_REGISTERS ||
		    r->wqty < 1 || r->wqty > MODBUS_MAX_WR_WRITE_REGISTERS ||
		    bc != 2u * r->wqty || plen != 10u + bc)
			return MBEX_ILLEGAL_VALUE;
		r->values = pdu + 10;
		r->values_len = bc;
		return 0;
	}
	return MBEX_ILLEGAL_FUNCTION;
}
