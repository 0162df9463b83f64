#!/usr/bin/python3
"""An independent Modbus TCP peer for parapick's tests: Debian's python3-pymodbus serving the
HIWIN register map of shared/HIWIN.md on 127.0.0.1.

Not our code on the wire: pymodbus frames every answer, so a test passing against it shows that the
client's bytes are standard Modbus TCP, not merely what our own fake expects. The register map:
  IR 300..311 joints, IR 400..411 pose (int32 low word first, x1000), IR 524 motion state (1 idle);
  HR 200 trigger, HR 201.. mailbox; coils and discrete inputs 0..1999.
A 0 -> 1 write of HR 200 executes the mailbox at once: PTP copies its target into the pose
registers (a move that is over before the first poll), STOP counts. Addresses are 0-based
(zero_mode=True), as HRSS uses them. Registers end at 1999: reading past them is an exception.

Prints "ready PORT" on stdout once listening; runs until SIGTERM or SIGINT.
"""
import asyncio
import signal
import sys

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server.async_io import ModbusTcpServer
from pymodbus.transaction import ModbusSocketFramer

SIZE = 2000
TRIGGER, COMMAND, POSE, JOINTS, STATE, RESULT = 200, 201, 400, 300, 524, 200


def words(values):
    out = []
    for v in values:
        n = round(v * 1000) & 0xFFFFFFFF
        out += [n & 0xFFFF, n >> 16]
    return out


class Mailbox(ModbusSequentialDataBlock):
    """Holding registers whose trigger runs the mailbox command."""

    def __init__(self, inputs):
        super().__init__(0, [0] * SIZE)
        self.inputs = inputs
        self.stops = 0

    def setValues(self, address, values):  # noqa: N802 (pymodbus's name)
        old = self.getValues(TRIGGER, 1)[0]
        super().setValues(address, values)
        new = self.getValues(TRIGGER, 1)[0]
        if old == 0 and new == 1:
            command = self.getValues(COMMAND, 1)[0]
            if command == 0 and self.getValues(COMMAND + 1, 1)[0] == 1:
                self.inputs.setValues(POSE, self.getValues(COMMAND + 2, 12))
                self.inputs.setValues(RESULT, [1])
            elif command == 6:
                self.stops += 1
                self.inputs.setValues(RESULT, [1])
            else:
                self.inputs.setValues(RESULT, [0])


async def main():
    inputs = ModbusSequentialDataBlock(0, [0] * SIZE)
    inputs.setValues(POSE, words([450, 0, 400, 180, 0, 0]))
    inputs.setValues(JOINTS, words([0, 10, -20, 0, 30, 0]))
    inputs.setValues(STATE, [1])
    store = ModbusSlaveContext(
        di=ModbusSequentialDataBlock(0, [0] * SIZE),
        co=ModbusSequentialDataBlock(0, [0] * SIZE),
        hr=Mailbox(inputs),
        ir=inputs,
        zero_mode=True,
    )
    # Discrete input 309 (DI10) is on, so that a test can tell bits apart.
    store.store["d"].setValues(309, [1])
    context = ModbusServerContext(slaves=store, single=True)
    server = ModbusTcpServer(context, ModbusSocketFramer, address=("127.0.0.1", int(sys.argv[1]) if len(sys.argv) > 1 else 0))
    task = asyncio.ensure_future(server.serve_forever())
    await server.serving
    print(f"ready {server.server.sockets[0].getsockname()[1]}", flush=True)
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for s in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(s, stop.set)
    await stop.wait()
    task.cancel()
    await server.shutdown()


if __name__ == "__main__":
    asyncio.run(main())
