"""The node base every dompi service stands on: a Zenoh session and one dispatch thread.

Zenoh delivers samples on its own threads, where nothing may block or call Zenoh. So a
subscription's callback only appends the raw payload to that subscription's bounded queue (the
oldest sample is dropped when it is full, and counted); decoding, the handler and the timers all
run on the node's own dispatch thread, one at a time, so service code needs no locks. A payload
that does not decode is counted, logged (throttled) and dropped; a handler that raises is counted
and logged, and the node goes on. Counters are readable in-process (``node.counters()``) and over
the bus: every node answers Zenoh queries on ``dompi/<robot>/stats/<service>`` with JSON. On
SIGTERM a node ends promptly: the wait for Zenoh's close is bounded (``node.close_timeout_s``).

Typical use::

    node = Node("planner")
    node.subscribe("odom", Odometry, on_odom)
    node.timer(0.05, plan_once)
    node.spin()          # until SIGINT/SIGTERM or node.stop()
"""

from __future__ import annotations

import argparse
import gc
import json
import logging
import os
import queue
import re
import signal
import socket
import sys
import threading
import time
from collections import deque
from dataclasses import asdict, dataclass
from typing import Callable

import zenoh

from . import keys, logs, secure
from .config import Config, load
from .errors import UserError
from .msgs import DecodeError, Message

# Upper bound on how late the dispatch loop notices a stop request made by a signal handler,
# which must not take locks (it may interrupt the very thread that holds them).
_POLL_S = 0.05
# How long a publish waits for a full link queue before Zenoh drops the message (microseconds).
DROP_WAIT_KEY = "transport/link/tx/queue/congestion_control/drop/wait_before_drop"


@dataclass
class TopicCounters:
    """What happened to the samples of one subscription."""

    received: int = 0          # samples that arrived from Zenoh
    dropped_overflow: int = 0  # discarded because the queue was full (the oldest goes)
    dropped_decode: int = 0    # discarded because they were not a valid message of the type
    handled: int = 0           # handler returned normally
    handler_errors: int = 0    # handler raised


class Subscription:
    """One subscribed topic: its bounded queue, its handler and its counters."""

    def __init__(self, topic: str, key: str, msg_type: type[Message], handler, depth: int):
        self.topic = topic
        self.key = key
        self.msg_type = msg_type
        self.handler = handler
        self.queue: deque[tuple[bytes, float]] = deque(maxlen=depth)  # (payload, arrival)
        self.counters = TopicCounters()
        self.zenoh_subscriber = None


class Timer:
    """A periodic callback on the dispatch thread; late ticks are skipped and counted, not bunched."""

    def __init__(self, period_s: float, callback: Callable[[], None]):
        if not period_s > 0:
            raise ValueError(f"timer period must be > 0 s (got {period_s})")
        self.period_s = period_s
        self.callback = callback
        self.next_due = time.monotonic() + period_s
        self.ticks = 0
        self.overruns = 0
        self.errors = 0
        self.cancelled = False

    def cancel(self) -> None:
        self.cancelled = True


def _short(exc: BaseException) -> str:
    """Zenoh errors end with a Rust source location; a user needs only the sentence."""
    return re.sub(r"\s+at \S+\.rs:\d+\.?", "", str(exc)).strip()


class Node:
    """A dompi process on the bus: publish, subscribe, timers, liveliness, clean shutdown."""

    def __init__(
        self,
        name: str,
        config: Config | None = None,
        *,
        robot: str | None = None,
        router: str | None = None,
        mode: str | None = None,
    ):
        if not re.match(r"^[A-Za-z0-9_-]+$", name):
            raise ValueError(f"node name {name!r} must be letters, digits, '_' or '-'")
        self.name = name
        self.config = config or load()
        self.robot = robot or self.config.robot
        keys.check_robot(self.robot)
        self.router = router or self.config.zenoh.router
        self.mode = mode or self.config.zenoh.mode
        self.log = logs.setup(name)
        self._throttle = logs.Throttle(self.log, self.config.node.log_throttle_s)
        self._session: zenoh.Session | None = None
        self._token = None
        self._stats_queryable = None
        self._publishers: dict[str, zenoh.Publisher] = {}
        self._published: dict[str, int] = {}
        self._subs: list[Subscription] = []
        self._timers: list[Timer] = []
        self._wake: queue.SimpleQueue = queue.SimpleQueue()
        # Wall-clock time the message now being handled reached this process (Zenoh callback),
        # so a handler can tell transport delay from its own queueing delay.
        self.arrival_time = 0.0
        self._stopping = False
        self._thread: threading.Thread | None = None
        self._lock = threading.Lock()  # guards declarations made from other threads
        self._extra_counters: dict[str, Callable[[], dict]] = {}
        self._on_close: list[Callable[[], None]] = []
        self._posted = 0
        self._posted_errors = 0
        self._watches: list[tuple[str, Callable[[bool], None]]] = []
        self._watch_subs: list = []
        self.close_abandoned = False   # the session did not close within close_timeout_s

    # ------------------------------------------------------------------ connection

    def zenoh_config(self) -> zenoh.Config:
        """Session config: our mode and endpoint, multicast scouting off, loopback listening."""
        z = self.config.zenoh
        cfg = zenoh.Config()
        cfg.insert_json5("mode", json.dumps(self.mode))
        cfg.insert_json5("connect/endpoints", json.dumps([self.router]))
        cfg.insert_json5("connect/timeout_ms", str(int(z.connect_timeout_s * 1000)))
        # after a lost router, look for it again soon and often: services resume within seconds
        cfg.insert_json5("connect/retry", json.dumps({"period_init_ms": 200, "period_max_ms": 1000,
                                                      "period_increase_factor": 1.5}))
        cfg.insert_json5("scouting/multicast/enabled", "false")
        cfg.insert_json5(DROP_WAIT_KEY, str(int(round(z.wait_before_drop_ms * 1000))))
        if self.mode == "peer":
            # A peer listens on every interface by default; keep it on loopback unless told.
            cfg.insert_json5("listen/endpoints", json.dumps(z.listen or ["tcp/127.0.0.1:0"]))
        if z.certs:
            secure.check_endpoint(self.router)
            secure.client_tls(cfg, z.certs, secure.identity(self.name, self.robot, z.identity))
        elif self.router.startswith("tls/"):
            raise UserError(f"zenoh.router is {self.router}, a TLS endpoint: set zenoh.certs "
                            "(DOMPI_CERTS) to a `dompi certs` directory")
        return cfg

    @property
    def connected(self) -> bool:
        return self._session is not None

    @property
    def session(self) -> zenoh.Session:
        """The open Zenoh session, for the rare tool that needs more than publish/subscribe."""
        if self._session is None:
            raise RuntimeError(f"node {self.name} is not connected")
        return self._session

    def open(self, within_s: float | None = None) -> bool:
        """Connect, retrying while the router is unreachable; False if stopped before connecting,
        or (for tools) if nothing answered ``within_s`` seconds."""
        if self._session is not None:
            return True
        retry_s = self.config.zenoh.connect_retry_s
        give_up = None if within_s is None else time.monotonic() + within_s
        attempts = 0
        while not self._stopping:
            if give_up is not None and attempts and time.monotonic() >= give_up:
                return False
            try:
                session = zenoh.open(self.zenoh_config())
                break
            except zenoh.ZError as exc:
                attempts += 1
                reason = _short(exc)
                if reason.startswith("Unable to connect"):
                    reason = "no answer" + (
                        f" within {self.config.zenoh.connect_timeout_s:g} s"
                        if "Timeout" in reason else "")
                if give_up is not None:       # a tool says it once, when it gives up
                    self._sleep(min(retry_s, max(0.0, give_up - time.monotonic())))
                    continue
                self._throttle.warning(
                    "connect",
                    f"cannot reach the zenoh router at {self.router} ({reason}); "
                    f"retrying every {retry_s:g} s",
                )
                self._sleep(retry_s)
        else:
            return False
        with self._lock:
            self._session = session
            for sub in self._subs:
                self._declare_subscriber(sub)
            for service, on_change in self._watches:
                self._declare_watch(service, on_change)
            self._token = session.liveliness().declare_token(keys.health_key(self.name, self.robot))
            self._stats_queryable = session.declare_queryable(
                keys.key(f"stats/{self.name}", self.robot)
            )
        self.log.info(
            "connected to %s as %s%s", self.router, self.mode,
            f" after {attempts} failed attempt(s)" if attempts else "",
        )
        return True

    def _sleep(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while not self._stopping and time.monotonic() < end:
            time.sleep(min(_POLL_S, max(0.0, end - time.monotonic())))

    # ------------------------------------------------------------------ publish

    def publisher(self, topic: str, *, priority: zenoh.Priority | None = None,
                  express: bool | None = None) -> zenoh.Publisher:
        """Declare (once) the publisher of ``topic``; ``publish`` does this with defaults."""
        pub = self._publishers.get(topic)
        if pub is None:
            if self._session is None:
                raise RuntimeError(f"node {self.name} is not connected; call open() or spin() first")
            express = self.config.node.express if express is None else express
            options = {"express": express, "congestion_control": zenoh.CongestionControl.DROP}
            if priority is not None:
                options["priority"] = priority
            with self._lock:
                pub = self._session.declare_publisher(keys.key(topic, self.robot), **options)
                self._publishers[topic] = pub
        return pub

    def publish(self, topic: str, msg: Message) -> None:
        """Send ``msg`` on ``topic``: its ``seq`` is set from this node's per-topic count, and a
        zero ``stamp`` is set to now (a stamp the caller set, e.g. a scan's, is kept)."""
        count = self._published.get(topic, 0)
        msg.seq = count
        if msg.stamp == 0.0:
            msg.stamp = time.time()
        payload = msg.encode()
        self.publisher(topic).put(payload)
        self._published[topic] = count + 1

    # ------------------------------------------------------------------ subscribe and timers

    def subscribe(self, topic: str, msg_type: type[Message], handler: Callable[[Message], None],
                  *, depth: int | None = None) -> Subscription:
        """Call ``handler(msg)`` on the dispatch thread for each valid ``msg_type`` on ``topic``."""
        depth = depth or self.config.node.queue_depth
        sub = Subscription(topic, keys.key(topic, self.robot), msg_type, handler, depth)
        with self._lock:
            self._subs.append(sub)
            if self._session is not None:
                self._declare_subscriber(sub)
        return sub

    def _declare_subscriber(self, sub: Subscription) -> None:
        wake = self._wake
        queue = sub.queue
        counters = sub.counters

        def on_sample(sample: zenoh.Sample) -> None:
            # Zenoh's thread: copy the bytes out, queue them, wake the dispatcher. Nothing else.
            item = (sample.payload.to_bytes(), time.time())
            if len(queue) == queue.maxlen:
                counters.dropped_overflow += 1
            queue.append(item)  # deque.append is atomic; a full deque drops its oldest
            counters.received += 1
            wake.put(sub)

        sub.zenoh_subscriber = self._session.declare_subscriber(sub.key, on_sample)

    def timer(self, period_s: float, callback: Callable[[], None]) -> Timer:
        """Call ``callback()`` every ``period_s`` seconds on the dispatch thread."""
        t = Timer(period_s, callback)
        with self._lock:
            self._timers.append(t)
        return t

    # ------------------------------------------------------------------ dispatch

    def spin(self, install_signals: bool = True) -> None:
        """Connect, then dispatch in this thread until SIGINT/SIGTERM or :meth:`stop`; then close."""
        unwatch = None
        if install_signals and threading.current_thread() is threading.main_thread():
            signal.signal(signal.SIGINT, self._on_signal)
            signal.signal(signal.SIGTERM, self._on_signal)
            unwatch = self._watch_signals()
        try:
            if self.open():
                self._dispatch_until_stopped()
        finally:
            self.close()
            if unwatch is not None:
                unwatch()
        if self.close_abandoned:
            # a Zenoh close that hangs would also hang the interpreter's exit; the hooks have
            # run and the logs are flushed, so the process ends now, as SIGTERM asked
            logging.shutdown()
            for stream in (sys.stdout, sys.stderr):
                stream.flush()
            os._exit(0)

    def start(self) -> "Node":
        """Connect in this thread, then dispatch on a background thread (for tools and tests)."""
        if not self.open():
            raise RuntimeError(f"node {self.name} was stopped before it connected")
        self._thread = threading.Thread(target=self._dispatch_until_stopped,
                                        name=f"dompi-{self.name}", daemon=True)
        self._thread.start()
        return self

    def stop(self) -> None:
        """Ask the dispatch loop to end (safe from any thread, not from a signal handler)."""
        self._stopping = True
        self._wake.put(None)

    @property
    def stopping(self) -> bool:
        return self._stopping

    def _on_signal(self, signum, _frame) -> None:
        # Only a flag: locks here could deadlock against the interrupted thread.
        self._stopping = True

    def _watch_signals(self) -> Callable[[], None]:
        """A second way for SIGINT/SIGTERM to reach the loop: CPython's C handler writes each
        signal's number to the wakeup fd from whichever thread the kernel picked, and a thread
        reading it stops the node. The Python handler runs only once the main thread's eval
        loop is told to, and that can be missed (seen in CI: a node still dispatching 5 s after
        SIGTERM, its handler never run; why is not known). Returns the undo."""
        reader, writer = socket.socketpair()
        writer.setblocking(False)
        try:
            previous = signal.set_wakeup_fd(writer.fileno(), warn_on_full_buffer=False)
        except ValueError:                 # not the main thread of the main interpreter
            reader.close()
            writer.close()
            return lambda: None
        wanted = {int(signal.SIGINT), int(signal.SIGTERM)}

        def watch() -> None:
            while True:
                try:
                    data = reader.recv(64)
                except OSError:
                    return
                if not data:
                    return
                if wanted & set(data):
                    self.stop()

        threading.Thread(target=watch, name=f"dompi-{self.name}-signals", daemon=True).start()

        def undo() -> None:
            signal.set_wakeup_fd(previous)
            try:
                reader.shutdown(socket.SHUT_RDWR)
            except OSError:
                pass
            reader.close()
            writer.close()

        return undo

    def _dispatch_until_stopped(self) -> None:
        while not self._stopping:
            self.dispatch_once(_POLL_S)

    def dispatch_once(self, max_wait_s: float) -> None:
        """Wait up to ``max_wait_s`` for work, then drain every queue and run due timers."""
        now = time.monotonic()
        wait = max_wait_s
        for t in self._timers:
            if not t.cancelled:
                wait = min(wait, t.next_due - now)
        try:
            self._drain(self._wake.get(timeout=max(wait, 0.0)) if wait > 0 else self._wake.get_nowait())
            # everything else that is already waiting, without sleeping again; a stop request
            # is honoured between two messages (a busy subscription must not hold it off)
            while not self._stopping:
                self._drain(self._wake.get_nowait())
        except queue.Empty:
            pass
        self._run_due_timers()
        self._answer_stats_queries()

    def watch_liveliness(self, service: str, on_change: Callable[[bool], None]) -> None:
        """Call ``on_change(alive)`` on the dispatch thread when ``service``'s liveliness token
        appears or vanishes (a killed process's token goes within milliseconds: its session
        dies with it). Tokens alive before the call are reported too."""
        self._watches.append((service, on_change))
        with self._lock:
            if self._session is not None:
                self._declare_watch(service, on_change)

    def _declare_watch(self, service: str, on_change: Callable[[bool], None]) -> None:
        def on_sample(sample: zenoh.Sample) -> None:   # Zenoh's thread: hand over, nothing else
            alive = sample.kind == zenoh.SampleKind.PUT
            self._wake.put(lambda: on_change(alive))

        sub = self._session.liveliness().declare_subscriber(
            keys.health_key(service, self.robot), on_sample, history=True)
        self._watch_subs.append(sub)

    def call_soon(self, fn: Callable[[], None]) -> None:
        """Run ``fn`` on the dispatch thread as soon as it is free: how a device thread (a serial
        port, a CAN bus) hands its data to the node without polling and without locks."""
        self._wake.put(fn)

    def _drain(self, sub) -> None:
        # A wake-up names the subscription that got data; its deque may already be empty when an
        # earlier wake-up drained it, and None is only a nudge from stop(). A callable was posted.
        if sub is not None and not isinstance(sub, Subscription):
            try:
                sub()
                self._posted += 1
            except Exception as exc:
                self._posted_errors += 1
                self._throttle.warning("posted", f"posted call failed: {type(exc).__name__}: {exc}",
                                       exc_info=True)
            return
        while sub is not None and sub.queue and not self._stopping:
            try:
                payload, self.arrival_time = sub.queue.popleft()
            except IndexError:
                return
            self._deliver(sub, payload)

    def _deliver(self, sub: Subscription, payload: bytes) -> None:
        try:
            msg = sub.msg_type.decode(payload)
        except DecodeError as exc:
            sub.counters.dropped_decode += 1
            self._throttle.warning(
                f"decode:{sub.topic}",
                f"dropped a bad {sub.msg_type.__name__} on {sub.key}: {exc} "
                f"({sub.counters.dropped_decode} dropped so far)",
            )
            return
        try:
            sub.handler(msg)
            sub.counters.handled += 1
        except Exception as exc:
            sub.counters.handler_errors += 1
            self._throttle.warning(
                f"handler:{sub.topic}",
                f"handler for {sub.key} raised {type(exc).__name__}: {exc}", exc_info=True,
            )

    def _run_due_timers(self) -> None:
        now = time.monotonic()
        for t in list(self._timers):
            if t.cancelled or now < t.next_due:
                continue
            t.ticks += 1
            try:
                t.callback()
            except Exception as exc:
                t.errors += 1
                self._throttle.warning(
                    f"timer:{id(t)}", f"timer callback raised {type(exc).__name__}: {exc}",
                    exc_info=True,
                )
            t.next_due += t.period_s
            late = time.monotonic() - t.next_due
            if late > 0:
                skipped = int(late // t.period_s) + 1
                t.overruns += skipped
                t.next_due += skipped * t.period_s

    def _answer_stats_queries(self) -> None:
        q = self._stats_queryable
        if q is None:
            return
        while True:
            query = q.try_recv()
            if query is None:
                return
            try:
                # its own concrete key: replies to a wildcard query are consolidated per key
                query.reply(keys.key(f"stats/{self.name}", self.robot), json.dumps(self.counters()))
            except zenoh.ZError as exc:
                self._throttle.warning("stats", f"could not answer a stats query: {_short(exc)}")

    def warn_throttled(self, cause: str, message: str) -> None:
        """A warning logged at most once per log_throttle_s for each cause."""
        self._throttle.warning(cause, message)

    # ------------------------------------------------------------------ introspection

    def add_counters(self, name: str, provider: Callable[[], dict]) -> None:
        """A service's own counters (CAN errors, device drops), reported with the node's."""
        self._extra_counters[name] = provider

    def on_close(self, callback: Callable[[], None]) -> None:
        """Run before the session closes (stop a device thread, release a port)."""
        self._on_close.append(callback)

    def counters(self) -> dict:
        """Per-topic subscription counters, publish counts and timer overruns, as plain data."""
        return {
            **{name: provider() for name, provider in self._extra_counters.items()},
            "node": self.name,
            "subscriptions": {s.topic: asdict(s.counters) for s in self._subs},
            "published": dict(self._published),
            "timers": [
                {"period_s": t.period_s, "ticks": t.ticks, "overruns": t.overruns, "errors": t.errors}
                for t in self._timers
            ],
            "posted": {"calls": self._posted, "errors": self._posted_errors},
        }

    # ------------------------------------------------------------------ shutdown

    def close(self) -> None:
        """Undeclare everything and close the session; safe to call twice."""
        self.stop()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0)
        callbacks, self._on_close = self._on_close, []
        for callback in callbacks:
            try:
                callback()
            except Exception as exc:  # noqa: BLE001 - shutdown must go on
                self.log.warning("close hook failed: %s", exc)
        with self._lock:
            session, self._session = self._session, None
            if session is None:
                return
            entities = [sub.zenoh_subscriber for sub in self._subs if sub.zenoh_subscriber is not None]
            for sub in self._subs:
                sub.zenoh_subscriber = None
            entities += [e for e in (self._stats_queryable, self._token, *self._publishers.values(),
                                     *self._watch_subs) if e is not None]
            self._stats_queryable = self._token = None
            self._publishers.clear()
            self._watch_subs.clear()
        # Zenoh's close can block for seconds (a link mid-reconnect or losing packets waits out
        # its own timeout), and so can an undeclare, which tells the router; a service must still
        # end promptly on SIGTERM, so the wait for both is bounded
        closer = threading.Thread(target=self._close_session, args=(session, entities),
                                  name=f"close-{self.name}", daemon=True)
        closer.start()
        closer.join(self.config.node.close_timeout_s)
        if closer.is_alive():
            self.close_abandoned = True
            self.log.warning("zenoh session did not close within %g s; left to the process's exit",
                             self.config.node.close_timeout_s)
            return
        self.log.info("closed")

    def _close_session(self, session, entities) -> None:
        """Undeclare ``entities`` (subscribers, publishers, the token, the queryable), then
        close ``session``; on the closer thread that :meth:`close` waits a bounded time for."""
        try:
            for entity in entities:
                entity.undeclare()
            session.close()
        except zenoh.ZError as exc:
            self.log.warning("zenoh session close: %s", exc)

    def __enter__(self) -> "Node":
        if not self.open():
            raise RuntimeError(f"node {self.name} was stopped before it connected")
        return self

    def __exit__(self, *_exc) -> None:
        self.close()


def service_parser(prog: str, description: str) -> argparse.ArgumentParser:
    """The command line every service shares; a service adds its own options to it."""
    ap = argparse.ArgumentParser(prog=prog, description=description)
    ap.add_argument("--check-config", action="store_true",
                    help="check this service's configuration (file, environment, device "
                         "addresses) and exit: 0 good, 2 refused with the key named; starts nothing")
    return ap


def run_service(name: str, section: str, params_cls: type, build: Callable, adjust=None,
                check: Callable | None = None, check_only: bool = False) -> int:
    """The ``main`` of every service: load its section and ``check(params)`` its device
    addresses (a bad value is one line and exit 2), then, unless ``check_only``, open the node,
    let ``build(node, params)`` wire the service, spin until a signal."""
    log = logs.setup(name)
    try:
        cfg = load()
        params = cfg.section(section, params_cls)
        if adjust is not None:
            params = adjust(params)
        if check is not None:
            check(params)
    except UserError as exc:
        log.error("%s", exc)
        return 2
    if check_only:
        log.debug("configuration good")
        return 0
    node = Node(name, cfg)
    try:
        build(node, params)
    except UserError as exc:          # a device that cannot be served, a missing scenario
        log.error("%s", exc)
        node.close()
        return 2
    # what exists now (modules, compiled kernels, warm-up state) lives as long as the process:
    # keep it out of the collector's way, so a full collection cannot stall a cycle
    gc.collect()
    gc.freeze()
    node.spin()
    return 0
