"""Executors with rclpy's interface: run queued callbacks and due timers on one thread."""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import TYPE_CHECKING

from fg_nodes.runtime.context import Context, get_default_context

if TYPE_CHECKING:
    from fg_nodes.runtime.node import Future, Node, Timer


class SingleThreadedExecutor:
    """Runs the callbacks of its nodes one at a time (``rclpy.executors.SingleThreadedExecutor``).

    A work item (a message, a request, a reply) is taken in arrival order (or
    in a seeded random order among subscriptions, see ``Context``); a timer
    fires when it is due on its clock. ``spin`` returns when the context shuts
    down or, with ``until_idle``, when nothing is queued and no timer is due.

    Timers on a wall clock (steady, system, ROS time without sim time) are also
    checked every :attr:`WALL_TIMER_CHECK_EVERY` work items, so a graph whose
    queue never runs dry (lock-step boards feeding each other) still runs its
    watchdogs; timers on sim time fire when the queue is empty, as before.
    """

    #: work items between two checks for due wall-clock timers while work is queued
    WALL_TIMER_CHECK_EVERY = 128

    def __init__(self, *, context: Context | None = None) -> None:
        self._context = context
        self._nodes: list[Node] = []
        self._items_since_wall_check = 0

    @property
    def context(self) -> Context:
        """The context whose work this executor runs."""
        if self._context is None:
            self._context = get_default_context()
        return self._context

    def add_node(self, node: Node) -> bool:
        """Run ``node``'s callbacks too."""
        if node in self._nodes:
            return False
        self._nodes.append(node)
        if self._context is None:
            self._context = node.context
        return True

    def remove_node(self, node: Node) -> None:
        """Stop running ``node``'s callbacks."""
        if node in self._nodes:
            self._nodes.remove(node)

    def get_nodes(self) -> list[Node]:
        """Nodes of this executor."""
        return list(self._nodes)

    def _due_timer(self, *, wall_only: bool = False) -> Timer | None:
        """The most overdue due timer (``wall_only``: of those not on sim time), or None."""
        best: Timer | None = None
        best_t = 0
        for node in self._nodes:
            for t in node.timers:
                if wall_only and t.clock.ros_time_is_active:
                    continue
                left = t.time_until_next_call()
                if left is not None and left <= 0 and (best is None or left < best_t):
                    best, best_t = t, left
        return best

    def _take_work(self, ctx: Context, nodes: set[Node]) -> Callable[[], None] | None:
        """The next work item, or a due wall-clock timer's callback every N items."""
        self._items_since_wall_check += 1
        if self._items_since_wall_check >= self.WALL_TIMER_CHECK_EVERY:
            self._items_since_wall_check = 0
            timer = self._due_timer(wall_only=True)
            if timer is not None:
                return timer._fire
        return ctx.take(nodes)

    def _next_wall_wait(self) -> float | None:
        """Seconds until the next wall-clock timer (None if no timer runs on wall time)."""
        waits = []
        for node in self._nodes:
            for t in node.timers:
                if t.clock.ros_time_is_active:
                    continue
                left = t.time_until_next_call()
                if left is not None:
                    waits.append(max(0.0, left / 1e9))
        return min(waits) if waits else None

    def spin_once(self, timeout_sec: float | None = None) -> bool:
        """Run one ready callback, waiting up to ``timeout_sec`` (None: forever) for one.

        Returns True if a callback ran.
        """
        ctx = self.context
        nodes = set(self._nodes)
        deadline = None if timeout_sec is None else time.monotonic() + timeout_sec
        while ctx.ok():
            fn = self._take_work(ctx, nodes)
            if fn is not None:
                fn()
                return True
            timer = self._due_timer()
            if timer is not None:
                timer._fire()
                return True
            wait = self._next_wall_wait()
            if deadline is not None:
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    return False
                wait = remaining if wait is None else min(wait, remaining)
            ctx.wait_for_work(0.05 if wait is None else min(wait, 0.05))
        return False

    def spin_until_idle(self, max_callbacks: int | None = None) -> int:
        """Run callbacks until nothing is queued and no timer is due; returns how many ran."""
        ctx = self.context
        nodes = set(self._nodes)
        count = 0
        while ctx.ok() and (max_callbacks is None or count < max_callbacks):
            fn = self._take_work(ctx, nodes)
            if fn is None:
                timer = self._due_timer()
                if timer is None:
                    if ctx.settle():
                        continue
                    break
                timer._fire()
            else:
                fn()
            count += 1
        return count

    def spin(self) -> None:
        """Run callbacks until the context shuts down."""
        while self.context.ok():
            self.spin_once(timeout_sec=0.1)

    def spin_until(self, predicate: Callable[[], bool], timeout_sec: float | None = None) -> bool:
        """Run callbacks until ``predicate()`` is true (or the timeout passes)."""
        deadline = None if timeout_sec is None else time.monotonic() + timeout_sec
        while self.context.ok():
            if predicate():
                return True
            remaining = None if deadline is None else deadline - time.monotonic()
            if remaining is not None and remaining <= 0:
                break
            self.spin_once(timeout_sec=0.01 if remaining is None else min(0.01, remaining))
        return bool(predicate())

    def spin_until_future_complete(self, future: Future, timeout_sec: float | None = None) -> None:
        """Run callbacks until ``future`` is done (or the timeout passes)."""
        self.spin_until(future.done, timeout_sec)

    def shutdown(self, timeout_sec: float | None = None) -> bool:
        """Forget the nodes."""
        self._nodes.clear()
        return True


def executor_for_context(context: Context) -> SingleThreadedExecutor:
    """An executor running every node of ``context``.

    In one process the server of a request made by one node may be another
    node of the same context, so waiting on a reply must run them all.
    """
    ex = SingleThreadedExecutor(context=context)
    for node in context.nodes:
        ex.add_node(node)
    return ex


def _executor_for(node: Node) -> SingleThreadedExecutor:
    ex = executor_for_context(node.context)
    ex.add_node(node)
    return ex


def spin(node: Node, executor: SingleThreadedExecutor | None = None) -> None:
    """``rclpy.spin``: run callbacks until shutdown (every node of the context runs)."""
    if executor is not None:
        executor.add_node(node)
        executor.spin()
        return
    _executor_for(node).spin()


def spin_once(node: Node, *, timeout_sec: float | None = None) -> None:
    """``rclpy.spin_once``."""
    _executor_for(node).spin_once(timeout_sec=timeout_sec)


def spin_until_future_complete(
    node: Node, future: Future, timeout_sec: float | None = None
) -> None:
    """``rclpy.spin_until_future_complete``."""
    _executor_for(node).spin_until_future_complete(future, timeout_sec)
