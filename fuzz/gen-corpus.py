#!/usr/bin/env python3
"""gen-corpus.py: writes the seed corpora fuzz/corpus/<target>/ and the
seed part of fuzz/regress/<target>/ from the real captures in
tests/fixtures/, etc/jakabridge.json and the tables in src/.

Run from anywhere: python3 fuzz/gen-corpus.py. Rewrites the seed-* files
of fuzz/corpus/ and of fuzz/regress/; it never touches other files there
(the open-* and fixed-* crash inputs are kept by hand). No seed may crash
a target: inputs of open bugs live in fuzz/regress/ only."""
import json
import os
import re
import struct

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIX = os.path.join(ROOT, "tests", "fixtures")


def fixture(name):
    with open(os.path.join(FIX, name), "rb") as f:
        return f.read()


def out(target, name, data, where="corpus"):
    d = os.path.join(ROOT, "fuzz", where, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def clean(target, where="corpus"):
    d = os.path.join(ROOT, "fuzz", where, target)
    if os.path.isdir(d):
        for n in os.listdir(d):
            if n.startswith("seed-"):
                os.unlink(os.path.join(d, n))


FULL = fixture("feed-frame-full-len8979.json")
V15 = fixture("feed-frame-v1.5-len3208.json")
GETDATA = fixture("get_data-reply-len6838.json")
REPLIES = [l for l in fixture("port10001-replies.txt").split(b"\n") if l]


def wire(obj):
    """JSON in the controller's wire form (", " and ": ")."""
    return json.dumps(obj, separators=(", ", ": ")).encode()


def with_len(obj):
    """A feed frame whose "len" is its own size, as the controller sends."""
    obj = dict(obj)
    obj.pop("len", None)
    n = 0
    for _ in range(5):
        text = wire(dict([("len", n)] + list(obj.items())))
        n = len(text)
    return wire(dict([("len", n)] + list(obj.items())))


# --- jsplit: flags, nsizes-1, sizes, stream -------------------------------
def js(flags, sizes, stream):
    return bytes([flags, (len(sizes) - 1) % 8]) + bytes(sizes) + stream


NORESYNC = 0x0E          # max_frame default (64 KiB), no resync
RESYNC = 0x0F            # max_frame default, resync "{\"len\""
SMALL = 0x0A             # max_frame 1024, no resync
SMALL_RS = 0x0B          # max_frame 1024, resync


def gen_jsplit():
    t = "jsplit"
    clean(t)
    out(t, "seed-full-chunks", js(NORESYNC, [200, 13, 1], FULL))
    out(t, "seed-full-resync", js(RESYNC, [255, 7], FULL))
    out(t, "seed-v15-bytes", js(NORESYNC, [1], V15))
    out(t, "seed-getdata-x64", js(NORESYNC | 0x10, [3, 1], GETDATA))
    out(t, "seed-two-frames-stuck", js(RESYNC, [97], V15 + FULL))
    out(t, "seed-cut-then-good", js(RESYNC, [64, 5],
                                    FULL[:5000] + V15))
    out(t, "seed-cut-then-good-noresync", js(NORESYNC, [64, 5],
                                             FULL[:5000] + V15))
    out(t, "seed-cut-inside-string", js(RESYNC, [31],
                                        V15[:V15.index(b'"errmsg"') + 4] +
                                        V15))
    out(t, "seed-oversize-1024", js(SMALL, [100], V15 + b"\r\n" + REPLIES[0]))
    out(t, "seed-oversize-resync", js(SMALL_RS, [50, 1], V15 + V15[:600] +
                                      REPLIES[1]))
    out(t, "seed-replies-blanks", js(NORESYNC, [9, 2],
                                     b" \n\t".join(REPLIES)))
    out(t, "seed-replies-garbage", js(NORESYNC, [4], b"xx}" +
                                      b"]]".join(REPLIES[:4]) + b"{"))
    out(t, "seed-escapes", js(RESYNC, [2, 3],
                              b'{"a": "\\"}{\\\\", "b": {"c": "}"}}'
                              b'{"len": 9, "x": {"len": 1}}'))
    out(t, "seed-nested-prefix-in-string", js(RESYNC, [5],
                                              b'{"s": "{\\"len\\": 1"}'
                                              b'{"len": 20}'))
    out(t, "seed-tiny-max", js(0x00, [1], b'{}{"a":1}{}'))
    out(t, "seed-max7-resync", js(0x03, [3], b'{"x":{"len":2}}{}'))
    # A cut frame whose resync prefix straddles two feeds.
    good = b'{"len": 21, "a": [1]}'
    out(t, "seed-prefix-straddles", js(RESYNC, [33, 3, 40],
                                       b'{"len": 77, "joint": [1.0, {"x": '
                                       + good + good))
    clean(t, "regress")
    out(t, "seed-cut-then-good", js(RESYNC, [64, 5], FULL[:5000] + V15),
        "regress")
    out(t, "seed-prefix-straddles", js(RESYNC, [33, 3, 40],
                                       b'{"len": 77, "joint": [1.0, {"x": '
                                       + good + good), "regress")


# --- feed_decode: one frame -------------------------------------------------
def gen_feed_decode():
    t = "feed_decode"
    clean(t)
    full = json.loads(FULL)
    v15 = json.loads(V15)
    out(t, "seed-full", FULL)
    out(t, "seed-v15", V15)
    out(t, "seed-getdata-reply", GETDATA)
    out(t, "seed-cut-full", FULL[:4096])
    out(t, "seed-cut-v15", V15[:1500])
    out(t, "seed-stuck", V15 + FULL)
    out(t, "seed-empty", b"{}")
    out(t, "seed-not-object", b"[1, 2, 3]")

    f = dict(v15)
    f["din"] = [1] * 300
    f["ain"] = [0.5] * 200
    f["tio_din"] = [True, False, "1", "x", None] * 5
    out(t, "seed-over-capacity", with_len(f))

    f = dict(v15)
    f["monitor_data"] = ["12338", True, "47.5", None, [], [[1.0] * 12] * 8,
                        1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    out(t, "seed-monitor-odd", with_len(f))

    f = dict(full)
    ex = dict(f.get("extio", {}))
    ex["status"] = json.dumps([[1, 0] * 40, [0] * 70, [1.5] * 40,
                               [2.5] * 40])
    ex["setup"] = "[[1], [2], [3]]"
    f["extio"] = ex
    extio_text = with_len(f)
    out(t, "seed-extio-text", extio_text)

    f = dict(full)
    f["torqsensor"] = [[3, ["192.168.2.100" * 5, "4008"], [1.5, [0, 0, 1, 9]]],
                       [1, 7, [1] * 8, [2] * 6, [3] * 6]]
    f["tio_rs_signals"] = [["sig" * 10, 1, 0, 40, 1, 10.0]] * 10 + [5]
    f["funcdi"] = [[1, 2, 3, 4], [-40000, 5], 7] * 8
    out(t, "seed-structured-odd", with_len(f))

    f = dict(v15)
    f["errcode"] = "0xffffffff1"
    f["errmsg"] = "E" * 300
    f["task_state"] = 1e999
    f["rapidrate"] = "1e999"
    f["enabled"] = "true"
    f["unknown_key"] = 1
    out(t, "seed-scalars-odd", with_len(f).replace(b"Infinity", b"1e999"))

    out(t, "seed-dup-keys", b'{"len": 40, "din": [1], "din": "x", '
        b'"din": [0, 1]}')
    # (NaN in monitor_data: fuzz/regress/feed_decode/open-monitor-nonfinite)
    clean(t, "regress")
    out(t, "seed-full", FULL, "regress")
    out(t, "seed-extio-text", extio_text, "regress")


# --- reply: one reply -------------------------------------------------------
def gen_reply():
    t = "reply"
    clean(t)
    for i, l in enumerate(REPLIES):
        out(t, "seed-line%d" % (i + 1), l)
    out(t, "seed-getdata", GETDATA)
    out(t, "seed-int-code", b'{"errorCode": -5, "errorMsg": "x", '
        b'"cmdName": "get_joint_pos"}')
    out(t, "seed-no-code", b'{"errorMsg": "", "cmdName": "power_on"}')
    out(t, "seed-null-code", b'{"errorCode": null, "cmdName": "power_on"}')
    out(t, "seed-blank-name", b'{"errorCode": "0", "cmdName": '
        b'"   get_tcp_pos"}')
    out(t, "seed-long", wire({"errorCode": "2147483648", "errorMsg": "m" * 400,
                              "cmdName": "n" * 100}))
    out(t, "seed-odd-codes", b'{"errorCode": "1e3", "errorMsg": 5, '
        b'"cmdName": 7}')
    out(t, "seed-not-object", b'["errorCode", "0"]')
    clean(t, "regress")
    out(t, "seed-line1", REPLIES[0], "regress")
    out(t, "seed-blank-name", b'{"errorCode": "0", "cmdName": '
        b'"   get_tcp_pos"}', "regress")


# --- modbus: flags, unit a, unit b, ADUs ------------------------------------
def adu(pdu, tid=1, unit=1):
    return struct.pack(">HHHB", tid, 0, len(pdu) + 1, unit) + pdu


def f32(v):
    return struct.pack(">f", v)


ANY = bytes([0x02, 1, 1])        # writable client, every unit answered


def gen_modbus():
    t = "modbus"
    clean(t)
    req = {
        "fc01-coils-320": struct.pack(">BHH", 1, 320, 2),
        "fc02-discrete-1000": struct.pack(">BHH", 2, 1000, 55),
        "fc03-holding-10": struct.pack(">BHH", 3, 10, 120),
        "fc04-input-0": struct.pack(">BHH", 4, 0, 71),
        "fc05-coil-320": struct.pack(">BHH", 5, 320, 0xFF00),
        "fc06-holding-10": struct.pack(">BHH", 6, 10, 0x1234),
        "fc0f-coils-320": struct.pack(">BHHBB", 0x0F, 320, 2, 1, 0x01),
        "fc10-holding-10": struct.pack(">BHHB", 0x10, 10, 10, 20) +
        bytes(range(20)),
        "fc11-report-id": bytes([0x11]),
        "fc16-mask-10": struct.pack(">BHHH", 0x16, 10, 0xFF00, 0x0012),
        "fc17-rw-10": struct.pack(">BHHHHB", 0x17, 10, 5, 20, 3, 6) +
        b"\x00\x01\x00\x02\x00\x03",
    }
    for i, (name, pdu) in enumerate(req.items()):
        out(t, "seed-" + name, ANY + adu(pdu, tid=0x100 + i))
    exc = {
        # unsupported function codes
        "exc-fc07": ANY + adu(bytes([0x07])),
        "exc-fc2b": ANY + adu(bytes([0x2B, 0x0E, 0x01, 0x00])),
        # (fc 0x81 and up: fuzz/regress/modbus/open-fc-high-exception)
        # read past the end of the input table
        "exc-read-past-end": ANY + adu(struct.pack(">BHH", 4, 11999, 2)),
        # quantity 0
        "exc-qty0": ANY + adu(struct.pack(">BHH", 3, 10, 0)),
        # write a read-only row (input registers are not writable; holding
        # 4200 is past the table) and a hole
        "exc-write-hole": ANY + adu(struct.pack(">BHH", 6, 150, 1)),
        # feed.field accepts 0..1
        "exc-value-range": ANY + adu(struct.pack(">BHH", 6, 4010, 2)),
        # half of a float32 (robot.aout_set at 1000)
        "exc-half-f32": ANY + adu(struct.pack(">BHH", 6, 1001, 0)),
        # a NaN float32
        "exc-nan-f32": ANY + adu(struct.pack(">BHHB", 0x10, 1000, 2, 4) +
                                 f32(float("nan"))),
        "ok-f32": ANY + adu(struct.pack(">BHHB", 0x10, 1000, 2, 4) +
                            f32(1.5)),
        # a read-only client writes
        "exc-read-only": bytes([0x03, 1, 1]) +
        adu(struct.pack(">BHH", 5, 320, 0xFF00)),
        # unit 9 is not answered (only 1 and 2)
        "exc-unit": bytes([0x00, 1, 2]) + adu(struct.pack(">BHH", 3, 10, 1),
                                              unit=9),
        # the PDU disagrees with the MBAP length
        "exc-bad-structure": ANY + adu(struct.pack(">BHHB", 3, 10, 1, 0)),
        # bad coil value
        "exc-coil-value": ANY + adu(struct.pack(">BHH", 5, 320, 0x1234)),
        # a stream: three requests, then a header that closes it
        "stream": ANY + adu(struct.pack(">BHH", 3, 10, 2), tid=1) +
        adu(struct.pack(">BHH", 6, 11, 7), tid=2) +
        adu(struct.pack(">BHH", 4, 70, 4), tid=3) +
        b"\x00\x04\x00\x01\x00\x06\x01",
        "stream-partial": ANY + adu(struct.pack(">BHH", 1, 0, 16)) +
        adu(struct.pack(">BHH", 2, 0, 8))[:9],
        # word order CDAB (bits 2-3) and a float write in it
        "cdab-f32": bytes([0x06, 0, 0]) +
        adu(struct.pack(">BHHB", 0x10, 1000, 2, 4) + f32(2.0)[2:] +
            f32(2.0)[:2]),
    }
    for name, data in exc.items():
        out(t, "seed-" + name, data)
    clean(t, "regress")
    out(t, "seed-stream", exc["stream"], "regress")
    out(t, "seed-fc10-holding-10", ANY + adu(req["fc10-holding-10"]),
        "regress")
    # A client that may write write group 3 (outputs) only, flags bits
    # 5-7: a DO coil and an analog output pass; an action coil, outputs
    # with an action coil in one FC 15, the mailbox seq and FC 23 get 01.
    out(t, "seed-one-group-outputs", bytes([0x62, 1, 1]) +
        adu(struct.pack(">BHH", 5, 0, 0xFF00), tid=1) +
        adu(struct.pack(">BHHB", 0x10, 1000, 2, 4) + f32(1.5), tid=2) +
        adu(struct.pack(">BHH", 5, 300, 0xFF00), tid=3) +
        adu(struct.pack(">BHHB", 0x0F, 0, 301, 38) + b"\xff" * 38, tid=4) +
        adu(struct.pack(">BHH", 6, 1, 7), tid=5) +
        adu(struct.pack(">BHHHHBH", 23, 0, 2, 0, 1, 2, 7), tid=6),
        "regress")


# --- config: the file -------------------------------------------------------
ROLE_GROUPS = (b'{"modbus": {"tls": {"roles": {"operator": "rw", "viewer": '
               b'"r", "io": {"write": ["safety", "outputs"]}, "none": '
               b'{"write": []}}}}}')


def gen_config():
    t = "config"
    clean(t)
    with open(os.path.join(ROOT, "etc", "jakabridge.json"), "rb") as f:
        shipped = f.read()
    cfg = json.loads(shipped)
    out(t, "seed-shipped", shipped)
    out(t, "seed-empty-object", b"{}\n")
    out(t, "seed-empty", b"")
    out(t, "seed-syntax", shipped[:200])

    c = json.loads(shipped)
    c["modbus"].update({"unit_ids": [0, 1, 247, 255],
                        "allow": ["192.168.10.0/24", "10.0.0.1", "fe80::/10",
                                  "::ffff:10.0.0.0/104"],
                        "read_only": ["192.168.10.77/32"],
                        "float_word_order": "DCBA", "listen": "::"})
    c["commands"]["deny"] = ["shutdown", "power_off", "joint_move"]
    c["safety"] = {"heartbeat_timeout_ms": 500,
                   "heartbeat_action": "disable_robot", "require_arm": True}
    c["log"]["level"] = "WARN"
    out(t, "seed-everything-set", json.dumps(c, indent=2).encode())

    for name, edit in [
        ("bad-port", lambda c: c["robot"].update({"command_port": 0})),
        ("bad-float", lambda c: c["robot"].update({"queue_length": 1.5})),
        ("unknown-key", lambda c: c["robot"].update({"hots": "x"})),
        ("unknown-section", lambda c: c.update({"robto": {}})),
        ("cross-backoff", lambda c: c["robot"].update(
            {"backoff_min_ms": 5000, "backoff_max_ms": 1000})),
        ("cross-heartbeat", lambda c: c["safety"].update(
            {"heartbeat_timeout_ms": 20})),
        ("bad-cidr", lambda c: c["modbus"].update({"allow": ["10.0.0.0/33"]})),
        ("bad-deny", lambda c: c["commands"].update({"deny": ["no_such"]})),
        ("bad-units", lambda c: c["modbus"].update({"unit_ids": [256]})),
        ("bad-listen", lambda c: c["modbus"].update({"listen": "localhost"})),
        ("long-host", lambda c: c["robot"].update({"host": "h" * 300})),
    ]:
        c = json.loads(shipped)
        edit(c)
        out(t, "seed-" + name, json.dumps(c, indent=2).encode())
    c = json.loads(shipped)
    c["modbus"]["allow"] = ["10.%d.0.0/16" % i for i in range(65)]
    out(t, "seed-too-many-networks", json.dumps(c).encode())
    c = json.loads(shipped)
    c["commands"]["deny"] = ["power_on"] * 33
    out(t, "seed-too-many-deny", json.dumps(c).encode())
    dup = shipped.replace(b'"port": 502,', b'"port": 502, "port": 503,')
    out(t, "seed-dup-key", dup)
    out(t, "seed-dup-section", b'{"log": {}, "log": {"level": "debug"}}')
    deep = b'{"robot": {"host": ' + b'[' * 20 + b']' * 20 + b'}}'
    out(t, "seed-deep", deep)
    out(t, "seed-escaped", b'{"robot": {"host": "a\\"b\\\\c\\u00e9\\n"}, '
        b'"modbus": {"listen": "0.0.0.0"}}')
    clean(t, "regress")
    out(t, "seed-shipped", shipped, "regress")
    out(t, "seed-escaped", b'{"robot": {"host": "a\\"b\\\\c\\u00e9\\n"}, '
        b'"modbus": {"listen": "0.0.0.0"}}', "regress")
    # Roles with write groups: config_print must give them back.
    out(t, "seed-role-groups", ROLE_GROUPS)
    out(t, "seed-role-groups", ROLE_GROUPS, "regress")


# --- codec: index, flags, 120 registers, reply ------------------------------
def command_index():
    with open(os.path.join(ROOT, "src", "robot", "cmd_table.c")) as f:
        src = f.read()
    tab = src[src.index("const struct cmd_def cmd_table[]"):]
    names = re.findall(r'^\t\{(\d+), "(\w+)"', tab, re.M)
    return {n: i for i, (_, n) in enumerate(names)}


def regs(words):
    words = list(words) + [0] * (120 - len(words))
    return b"".join(struct.pack(">H", w & 0xFFFF) for w in words[:120])


def f32w(v):
    hi, lo = struct.unpack(">HH", struct.pack(">f", v))
    return [hi, lo]


def i32w(v):
    hi, lo = struct.unpack(">HH", struct.pack(">i", v))
    return [hi, lo]


def text_words(s, nregs):
    b = s.encode() + b"\0" * (2 * nregs)
    return [b[2 * i] << 8 | b[2 * i + 1] for i in range(nregs)]


def gen_codec():
    t = "codec"
    clean(t)
    idx = command_index()

    def seed(name, cmd, flags, words, reply=b""):
        i = idx[cmd]
        data = struct.pack(">HB", i, flags) + regs(words) + reply
        out(t, "seed-" + name, data)
        return data

    jm = [0] + sum((f32w(v) for v in [10, 20, 30, 40, 50, 60]), []) + \
        f32w(30) + f32w(90) + f32w(0) + i32w(0) + [1, 0, 3, 1]
    seed("joint_move", "joint_move", 0, jm,
         b'{"errorCode": "0", "errorMsg": "", "cmdName": "joint_move"}')
    seed("joint_move-milli-cdab", "joint_move", 0x05,
         [1] + sum(([v & 0xFFFF, v >> 16] for v in
                    [10000, -20000 & 0xFFFFFFFF, 30, 40, 50, 60]), []))
    seed("jog", "jog", 0, [2, 1, 3] + f32w(0) + f32w(1.5))
    # (a NaN parameter: fuzz/regress/codec/open-nan-param)
    seed("getOptionalInfoConfig", "getOptionalInfoConfig", 0,
         text_words("ATTROPTIONALDATA", 16) + text_words("din", 16),
         b'{"errorCode": "0", "value": 1, "cmdName": "getOptionalInfoConfig"}')
    seed("setOptionalInfoConfig-bad-char", "setOptionalInfoConfig", 0,
         text_words("STAT\x01", 16) + text_words("errmsg", 16) + i32w(1))
    seed("send_tio_rs_command", "send_tio_rs_command", 0,
         [1, 5, 0x01, 0x03, 0x00, 0x00, 0x01])
    seed("send_tio_rs_command-too-long", "send_tio_rs_command", 0,
         [1, 117] + [0xFF] * 117)
    seed("get_digital_input_status", "get_digital_input_status", 0,
         [6] + i32w(1),
         wire({"errorCode": "0", "din_status": [1, 0, 1] * 40,
               "cmdName": "get_digital_input_status"}))
    seed("get_version", "get_version", 0, [],
         wire({"errorCode": "0", "robot_name": "Zu 7" * 20,
               "version": "1.7.1.46", "robot_id": 12345,
               "cmdName": "get_version"}))
    seed("get_robot_state", "get_robot_state", 0x08, [],
         b'{"errorCode": "0", "enable": "1", "power": 1e999, '
         b'"errcode": -5, "msg": ["x"], "cmdName": "get_robot_state"}')
    seed("get_installation_angle", "get_installation_angle", 0x02, [],
         b'{"errorCode": "0", "installation_angle": [[0, 0, 0, 1], '
         b'[180.0, "0", true, 9]], "cmdName": "get_installation_angle"}')
    seed("query_user_defined_variable", "query_user_defined_variable", 0,
         text_words("v1", 16),
         b'{"errorCode": "0", "alias": "v1", "type": 0, "value": 1.25}')
    seed("short-block", "joint_move", 0x08, [0, 1, 2])
    seed("get_funcdi_status", "get_funcdi_status", 0, [],
         b'{"errorCode": "0", "funcdi_status": [[0, 1], [1, 2]]}')
    clean(t, "regress")
    i = idx["joint_move"]
    out(t, "seed-joint_move", struct.pack(">HB", i, 0) + regs(jm) +
        b'{"errorCode": "0", "cmdName": "joint_move"}', "regress")
    out(t, "seed-get_digital_input_status",
        struct.pack(">HB", idx["get_digital_input_status"], 0) +
        regs([6] + i32w(1)) + wire({"errorCode": "0",
                                    "din_status": [1, 0] * 60}), "regress")


# --- tls: flags, then chunks (length byte, that many bytes as one record;
# length 0 lets the server run first). The seed corpus fuzz/corpus/tls/
# is kept by hand; these are the regression seeds test_fuzz_replay runs.
def gen_tls():
    t = "tls"

    def chunks(*parts, flags=0):
        b = bytes([flags])
        for p in parts:
            b += bytes([len(p)]) + p
        return b

    read76 = adu(struct.pack(">BHH", 4, 76, 1))
    clean(t, "regress")
    out(t, "seed-one-record", chunks(read76), "regress")
    out(t, "seed-write-then-read",
        chunks(adu(struct.pack(">BHH", 5, 0, 0xFF00), tid=2),
               adu(struct.pack(">BHH", 4, 76, 1), tid=3)), "regress")
    out(t, "seed-two-in-one",
        chunks(read76 + adu(struct.pack(">BHH", 4, 77, 1), tid=2)),
        "regress")
    # One request over three records, the server running between them.
    out(t, "seed-split", chunks(read76[:3], b"", read76[3:9], b"",
                                read76[9:]), "regress")
    # FC 23 on the mailbox head, then a read: write and read ranges.
    out(t, "seed-fc23",
        chunks(adu(struct.pack(">BHHHHBH", 23, 0, 2, 0, 1, 2, 7), tid=4),
               read76), "regress")
    # A broken MBAP header inside TLS: the server closes.
    out(t, "seed-bad-header",
        chunks(struct.pack(">HHHB", 3, 7, 6, 1) + read76[7:]), "regress")
    # A record that cannot decrypt after a good one (flags bit 0, 0xff).
    out(t, "seed-raw-after", chunks(read76, flags=1) + b"\xff" +
        b"\x17\x03\x03\x00\x10" + bytes(16), "regress")


if __name__ == "__main__":
    gen_jsplit()
    gen_feed_decode()
    gen_reply()
    gen_modbus()
    gen_config()
    gen_codec()
    gen_tls()
