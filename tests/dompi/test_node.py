"""The node base in-process, against the session's real router."""

from __future__ import annotations

import threading
import time

import pytest

from dompi.config import load
from dompi.msgs import CmdVel, EncodeError, Odometry
from dompi.node import Node
from conftest import wait_until


@pytest.fixture
def make_node(router, request):
    robot = "n" + str(abs(hash(request.node.nodeid)) % 10**8)
    nodes = []

    def make(name: str) -> Node:
        n = Node(name, load(env={}), robot=robot, router=router)
        nodes.append(n)
        return n

    yield make
    for n in nodes:
        n.close()




def connect(pub: Node, sub: Node, topic: str):
    sub.start()
    pub.open()
    publisher = pub.publisher(topic)
    assert wait_until(lambda: publisher.matching_status.matching)


def test_handler_errors_are_counted_and_later_messages_still_arrive(make_node):
    pub, sub = make_node("p"), make_node("s")
    got = []

    probes = []

    def handler(msg):
        if msg.v == 0.0:
            probes.append(msg.seq)
            return
        if msg.v < 0:
            raise RuntimeError("boom")
        got.append(msg.v)

    s = sub.subscribe("cmd_vel", CmdVel, handler)
    connect(pub, sub, "cmd_vel")
    # the route can still be settling when the publisher first matches: a probe through
    # first, so that none of those below is lost on the way and miscounted as the handler's
    assert wait_until(lambda: pub.publish("cmd_vel", CmdVel(v=0.0)) or bool(probes), interval=0.05)
    for v in (0.1, -1.0, 0.2, -1.0, 0.3):
        pub.publish("cmd_vel", CmdVel(v=v))
        time.sleep(0.01)
    assert wait_until(lambda: len(got) == 3)
    assert got == [0.1, 0.2, 0.3]
    assert s.counters.handler_errors == 2
    assert wait_until(lambda: s.counters.handled == 3 + len(probes))   # probes still in flight too


def test_a_full_queue_drops_the_oldest_and_counts_it(make_node):
    pub, sub = make_node("p"), make_node("s")
    release = threading.Event()
    seen = []

    def slow(msg):
        release.wait(5)
        seen.append(msg.seq)

    s = sub.subscribe("odom", Odometry, slow, depth=3)
    connect(pub, sub, "odom")
    for _ in range(40):
        pub.publish("odom", Odometry(x=1.0))
        time.sleep(0.002)
    assert wait_until(lambda: s.counters.received == 40)
    release.set()
    assert wait_until(lambda: s.counters.handled + s.counters.dropped_overflow == 40)
    assert s.counters.dropped_overflow >= 30
    assert seen[-1] == 39, "the newest sample must survive an overflow"


def test_publish_assigns_seq_and_keeps_a_set_stamp(make_node):
    pub, sub = make_node("p"), make_node("s")
    got = []
    sub.subscribe("cmd_vel", CmdVel, got.append)
    connect(pub, sub, "cmd_vel")
    pub.publish("cmd_vel", CmdVel(stamp=123.5, v=0.1))
    before = time.time()
    pub.publish("cmd_vel", CmdVel(v=0.2))
    assert wait_until(lambda: len(got) == 2)
    assert [m.seq for m in got] == [0, 1]
    assert got[0].stamp == 123.5
    assert before <= got[1].stamp <= time.time()


def test_publishing_an_invalid_message_raises_before_sending(make_node):
    pub = make_node("p")
    pub.open()
    with pytest.raises(EncodeError, match="CmdVel.v: must be finite"):
        pub.publish("cmd_vel", CmdVel(v=float("inf")))


def test_publish_before_connecting_is_a_clear_error(make_node):
    with pytest.raises(RuntimeError, match="not connected"):
        make_node("p").publish("cmd_vel", CmdVel())


def test_timers_tick_at_their_period_and_skip_when_late(make_node):
    node = make_node("t")
    fast = node.timer(0.05, lambda: None)
    slow = node.timer(0.05, lambda: time.sleep(0.12))
    node.start()
    time.sleep(1.0)
    node.stop()
    assert slow.overruns > 0, "a callback longer than its period must count overruns"
    assert 4 <= slow.ticks <= 10
    assert fast.ticks >= 5


def test_timer_errors_are_counted(make_node):
    node = make_node("t")
    t = node.timer(0.02, lambda: 1 / 0)
    node.start()
    assert wait_until(lambda: t.errors >= 3)


def test_bad_timer_period_is_refused(make_node):
    with pytest.raises(ValueError, match="period"):
        make_node("t").timer(0.0, lambda: None)


def test_a_publish_waits_for_a_full_link_queue_as_the_params_say():
    """Zenoh's own 1 ms lost a few percent of a 500 Hz stream on a loaded 2-core host; the
    session a node opens waits zenoh.wait_before_drop_ms, and an override reaches it."""
    from dompi.node import DROP_WAIT_KEY

    assert Node("w", load(env={})).zenoh_config().get_json(DROP_WAIT_KEY) == "20000"
    cfg = load(env={"DOMPI__ZENOH__WAIT_BEFORE_DROP_MS": "2.5"})
    assert Node("w", cfg).zenoh_config().get_json(DROP_WAIT_KEY) == "2500"


def test_the_router_file_waits_as_long_as_the_nodes():
    """The router forwards with its own queues: config/zenoh-router.json5 gives them the nodes'
    wait, and the config the router writes out for zenohd keeps it."""
    from dompi.node import DROP_WAIT_KEY
    from dompi.router import effective_config, router_config

    params = load(env={})
    cfg = router_config(params.resolve(params.zenoh.router_config))
    assert int(cfg.get_json(DROP_WAIT_KEY)) == round(params.zenoh.wait_before_drop_ms * 1000)
    drop = effective_config(cfg, False)["transport"]["link"]["tx"]["queue"]["congestion_control"]
    assert drop == {"drop": {"wait_before_drop": 20000}}
