"""10^4 random and mutated CAN frames into the bridge's decoder: nothing raises, counters rise,
and a valid frame afterwards still decodes."""

from __future__ import annotations

import random

import can

from services.base_bridge.bridge import BaseBridge
from services.base_bridge.params import BaseBridgeParams
from services.base_bridge.protocol import ChassisProtocol


def mutated_frames(n: int, seed: int = 11):
    rng = random.Random(seed)
    proto = ChassisProtocol()
    valid = [m for m in proto.db.messages if m.frame_id in proto.feedback_ids]
    for _ in range(n):
        kind = rng.random()
        if kind < 0.3:                                  # any identifier, any bytes
            yield can.Message(arbitration_id=rng.randrange(0x800), is_extended_id=False,
                              data=bytes(rng.randrange(256) for _ in range(rng.randrange(9))))
        elif kind < 0.7:                                # ours, bytes flipped, length changed
            m = rng.choice(valid)
            data = bytearray(rng.randbytes(m.length))
            cut = rng.randrange(10)
            yield can.Message(arbitration_id=m.frame_id, is_extended_id=False, data=bytes(data[:cut]))
        elif kind < 0.8:                                # error, remote and extended frames
            yield can.Message(arbitration_id=rng.randrange(0x200), is_error_frame=True,
                              data=rng.randbytes(8))
        elif kind < 0.9:
            yield can.Message(arbitration_id=rng.randrange(0x800), is_remote_frame=True, is_extended_id=False)
        else:
            yield can.Message(arbitration_id=rng.randrange(1 << 29), is_extended_id=True, data=rng.randbytes(8))


def test_ten_thousand_bad_frames_do_not_break_the_bridge():
    bridge = BaseBridge(BaseBridgeParams())
    bridge.set_bus_open(True)
    for k, msg in enumerate(mutated_frames(10_000)):
        bridge.on_frame(msg, now=k * 0.001)
        bridge.base_state(k * 0.001)                    # every field still encodes
        bridge.base_state(k * 0.001).encode()
    c = bridge.counters
    assert c.rx_frames == 10_000
    assert c.rx_malformed > 1000 and c.rx_foreign > 1000 and c.error_frames > 500
    # a good frame still works after all that
    m = bridge.protocol.db.get_message_by_name("MotionState")
    good = can.Message(arbitration_id=m.frame_id, is_extended_id=False,
                       data=m.encode({"linear_velocity": 0.25, "angular_velocity": 0.0, "counter": 1}))
    bridge.on_frame(good, now=11.0)
    assert bridge.odometry.v == 0.25
