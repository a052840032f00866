#!/usr/bin/python3
"""bench/pymodbus_server.py: the "do it yourself" peer for the Modbus
throughput figures: pymodbus' asyncio TCP server (python3-pymodbus, 3.0 on
Debian bookworm) on a datastore of the daemon's table sizes, so that the
same requests are legal on both.

    pymodbus_server.py PORT PORTS_FILE

Listens on 127.0.0.1:PORT, writes PORT to PORTS_FILE once serving, runs
until SIGTERM. bench/run skips it with a note when pymodbus is missing.
"""
import asyncio
import logging
import signal
import sys

from pymodbus.datastore import (ModbusSequentialDataBlock,
                                ModbusServerContext, ModbusSlaveContext)
from pymodbus.server import StartAsyncTcpServer


def context():
    # The daemon's table sizes (regmap.h): coils, discrete, holding, input.
    store = ModbusSlaveContext(
        co=ModbusSequentialDataBlock(0, [0] * 1000),
        di=ModbusSequentialDataBlock(0, [0] * 1200),
        hr=ModbusSequentialDataBlock(0, [0] * 4200),
        ir=ModbusSequentialDataBlock(0, [0] * 12000),
        zero_mode=True)
    return ModbusServerContext(slaves=store, single=True)


async def main(port, ports_file):
    loop = asyncio.get_running_loop()
    stop = loop.create_future()
    loop.add_signal_handler(signal.SIGTERM, stop.set_result, None)
    server = asyncio.ensure_future(
        StartAsyncTcpServer(context=context(), address=("127.0.0.1", port)))
    await asyncio.sleep(0.5)
    if server.done():
        server.result()  # raises what made it fail
    with open(ports_file, "w") as f:
        f.write("%d\n" % port)
    await stop
    server.cancel()


if __name__ == "__main__":
    logging.basicConfig(level=logging.ERROR)
    asyncio.run(main(int(sys.argv[1]), sys.argv[2]))
