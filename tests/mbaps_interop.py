#!/usr/bin/python3
"""Modbus/TCP Security clients not written here, for test_mbaps.c.

    mbaps_interop.py MODE PORT PKI NAME EXPECT

MODE: "ssl" (Python's ssl module, MBAP by hand), "pymodbus" (pymodbus 3.0's
AsyncModbusTlsClient with its socket framer: the spec keeps the MBAP
header, pymodbus' default TLS framer drops it) or "s_client" (openssl
s_client, driven over its stdin and stdout). NAME is a client certificate
of PKI ("-": none). EXPECT: "rw" (reads and writes), "r" (reads; a write
gets exception 01) or "refused" (no answer at all).

Reads input register 76 (bridge.boot_id) and writes coil 0. Prints what
it got and exits 0 when it was what EXPECT says, 1 when not, 77 when the
client is not installed (the reason on stdout).
"""
import asyncio
import os
import select
import socket
import ssl
import struct
import subprocess
import sys

READ = bytes([4, 0, 76, 0, 1])
WRITE = bytes([5, 0, 0, 0xFF, 0])


def context(pki, name):
    ctx = ssl.create_default_context(ssl.Purpose.SERVER_AUTH,
                                     cafile=os.path.join(pki, "ca.crt"))
    ctx.check_hostname = False   # connected by address; the CA still checks
    if name != "-":
        ctx.load_cert_chain(os.path.join(pki, name + ".crt"),
                            os.path.join(pki, name + ".key"))
    return ctx


def adu(tid, pdu):
    return struct.pack(">HHHB", tid, 0, len(pdu) + 1, 1) + pdu


def read_exact(read, n):
    out = b""
    while len(out) < n:
        chunk = read(n - len(out))
        if not chunk:
            raise EOFError("closed")
        out += chunk
    return out


def exchange(read, write, tid, pdu):
    """The answer's PDU to one request, or None when the link ended."""
    try:
        write(adu(tid, pdu))
        hdr = read_exact(read, 7)
        tid_r, _, length, _ = struct.unpack(">HHHB", hdr)
        body = read_exact(read, length - 1)
    except (OSError, EOFError, ssl.SSLError):
        return None
    if tid_r != tid:
        raise SystemExit("transaction id %d, sent %d" % (tid_r, tid))
    return body


def judge(expect, rd, wr):
    """rd, wr: "ok", "exc N" or "none"."""
    print("read:", rd, "write:", wr)
    want = {"rw": ("ok", "ok"), "r": ("ok", "exc 1"),
            "refused": ("none", "none")}[expect]
    return 0 if (rd, wr) == want else 1


def outcome(pdu, fc):
    if pdu is None:
        return "none"
    if pdu[0] == fc:
        return "ok"
    if pdu[0] == fc | 0x80:
        return "exc %d" % pdu[1]
    return "bad %r" % pdu


def run_ssl(port, pki, name, expect):
    ctx = context(pki, name)
    raw = socket.create_connection(("127.0.0.1", port), timeout=3)
    try:
        s = ctx.wrap_socket(raw)
    except (OSError, ssl.SSLError):
        return judge(expect, "none", "none")
    rd = outcome(exchange(s.recv, s.sendall, 1, READ), 4)
    wr = "none" if rd == "none" else \
        outcome(exchange(s.recv, s.sendall, 2, WRITE), 5)
    s.close()
    return judge(expect, rd, wr)


def run_s_client(port, pki, name, expect):
    cmd = ["openssl", "s_client", "-connect", "127.0.0.1:%d" % port,
           "-CAfile", os.path.join(pki, "ca.crt"), "-quiet",
           "-verify_return_error"]
    if name != "-":
        cmd += ["-cert", os.path.join(pki, name + ".crt"),
                "-key", os.path.join(pki, name + ".key")]
    try:
        p = subprocess.Popen(cmd, stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    except FileNotFoundError:
        print("SKIP: no openssl command")
        return 77
    fd = p.stdout.fileno()

    def read(n):
        r, _, _ = select.select([fd], [], [], 3)
        return os.read(fd, n) if r else b""

    def write(b):
        p.stdin.write(b)
        p.stdin.flush()

    try:
        rd = outcome(exchange(read, write, 1, READ), 4)
        wr = "none" if rd == "none" else outcome(exchange(read, write, 2,
                                                          WRITE), 5)
    except BrokenPipeError:
        rd = wr = "none"
    try:
        p.stdin.close()
    except BrokenPipeError:
        pass
    p.kill()
    p.wait()
    return judge(expect, rd, wr)


def run_pymodbus(port, pki, name, expect):
    try:
        from pymodbus.client import AsyncModbusTlsClient
        from pymodbus.transaction import ModbusSocketFramer
    except ImportError as e:
        print("SKIP: pymodbus 3 is not installed (%s)" % e)
        return 77

    async def go():
        c = AsyncModbusTlsClient("127.0.0.1", port=port,
                                 framer=ModbusSocketFramer,
                                 sslctx=context(pki, name), timeout=2,
                                 retries=0, reconnect_delay=0)
        try:
            await asyncio.wait_for(c.connect(), 3)
        except Exception:   # noqa: BLE001 (whatever the version raises)
            return judge(expect, "none", "none")
        if not c.connected:
            return judge(expect, "none", "none")

        async def one(call):
            try:
                r = await asyncio.wait_for(call, 3)
            except Exception:   # noqa: BLE001
                return "none"
            if r.isError():
                code = getattr(r, "exception_code", None)
                return "exc %d" % code if code is not None else "none"
            return "ok"
        rd = await one(c.read_input_registers(76, 1, slave=1))
        wr = "none" if rd == "none" else await one(
            c.write_coil(0, True, slave=1))
        await c.close()
        return judge(expect, rd, wr)
    return asyncio.run(go())


def main():
    if len(sys.argv) != 6:
        raise SystemExit(__doc__)
    mode, port, pki, name, expect = sys.argv[1:]
    run = {"ssl": run_ssl, "pymodbus": run_pymodbus,
           "s_client": run_s_client}[mode]
    sys.exit(run(int(port), pki, name, expect))


if __name__ == "__main__":
    main()
