"""The CAN link over a real slcan socket: a send that times out loses a frame, not the link."""

from __future__ import annotations

import logging
import socket
import time

import can

from services.base_bridge.bus_link import BusLink
from services.base_bridge.params import CanParams


def test_a_send_that_times_out_drops_the_frame_and_keeps_the_bus_open(monkeypatch, caplog):
    # an adapter that takes the connection and then reads nothing: the socket buffers fill and
    # python-can's slcan send (10 ms write timeout) times out, as a stalled adapter makes it
    server = socket.socket()
    server.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    server.bind(("127.0.0.1", 0))
    server.listen(1)
    monkeypatch.delenv("CAN_INTERFACE", raising=False)
    monkeypatch.delenv("CAN_CHANNEL", raising=False)
    p = CanParams(interface="slcan", channel=f"socket://127.0.0.1:{server.getsockname()[1]}")
    caplog.set_level(logging.INFO, logger="test")
    link = BusLink(p, logging.getLogger("test"), on_open=lambda: None)
    conn = None
    try:
        assert link._open()
        conn, _ = server.accept()
        msg = can.Message(arbitration_id=0x101, data=bytes(8), is_extended_id=False)
        sent = 0
        for _ in range(200_000):
            if not link.send(msg):
                break
            sent += 1
        assert link.tx_errors == 1, f"{sent} frames went out and none timed out"
        assert link.is_open and not link._reopen.is_set()     # the link stays, no reopen asked
        # one is a busy host, said at info; the adapter still not reading: a warning at the third
        assert [r.levelname for r in caplog.records if "timed out" in r.message] == ["INFO"]
        # the adapter still not reading: on a loaded host the first timeout may be a descheduled
        # thread (the bytes went out late), long before the buffers are full, and they hold some
        # 85,000 frames; so keep sending until three time out in a row, which must come once they
        # are full with nobody reading (the same bound as the first loop)
        for _ in range(200_000):
            link.send(msg)
            if link.tx_timeouts_in_row == 3:
                break
        assert link.tx_timeouts_in_row == 3
        levels = [r.levelname for r in caplog.records if "timed out" in r.message]
        assert levels[-1] == "WARNING" and set(levels[:-1]) == {"INFO"}, levels
        assert "3 in a row" in caplog.records[-1].message
        assert link.is_open and not link._reopen.is_set()
        conn.close()                                          # the adapter is gone: that is a failure
        conn = None
        for _ in range(200):                                  # once the reset has come back
            if not link.send(msg) and link._reopen.is_set():
                break
            time.sleep(0.01)
        assert link._reopen.is_set()
    finally:
        if conn is not None:
            conn.close()
        link._close()
        server.close()
