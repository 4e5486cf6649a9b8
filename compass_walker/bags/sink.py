"""The standalone lockstep runner into a bag: the topics, types and stamps the ROS nodes publish."""
from __future__ import annotations

import os

from ..components.messages import GaitFailureEvent
from ..components.runner import Message, Sink, run_lockstep
from ..config import WalkerConfig
from ..gait import StepRecord
from ..topics import TOPICS, WALKER_CONFIG, config_fields, stamp_ns, to_fields
from .writer import BagWriter


class BagSink:
    """A ``run_lockstep`` sink: each message goes to an open :class:`BagWriter` as the ROS nodes
    publish it (:func:`compass_walker.topics.to_fields`), at log time = stamp = ``round(t * 1e9)``."""

    def __init__(self, writer: BagWriter) -> None:
        self.writer = writer
        self._writers = {topic.name: writer.fields_writer(topic.name) for topic in TOPICS}

    def __call__(self, msg: Message) -> None:
        t_ns = stamp_ns(msg.t)
        for topic, fields in to_fields(msg):
            self._writers[topic](t_ns, fields)


def record_lockstep(path: str | os.PathLike[str], config: WalkerConfig, steps: int, storage: str = "mcap",
                    version: int | None = None, observer: Sink | None = None
                    ) -> tuple[list[StepRecord], GaitFailureEvent | None]:
    """:func:`~compass_walker.components.runner.run_lockstep` for ``steps`` steps, recorded into a new bag.

    ``/walker/config`` comes first (at t = 0) with ``config`` and ``steps``, so the bag says how to
    reproduce and analyse the run. ``path`` must not exist (:class:`BagExistsError`, raised before
    anything is simulated). ``storage``/``version`` as for :class:`BagWriter`; the standard types
    are Humble's for sqlite3, Jazzy's for mcap. ``observer`` also receives every message. If the
    walker falls, the bag ends with the ``/walker/gait_failure`` message. Returns what
    ``run_lockstep`` returns.
    """
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"steps must be an integer >= 1 (got {steps!r})")
    run_config = config.with_changes(steps=steps)
    writer = BagWriter(path, storage=storage, version=version,
                       distro="humble" if storage == "sqlite3" else "jazzy")
    with writer:
        writer.write(WALKER_CONFIG.name, 0, config_fields(run_config))
        bag_sink = BagSink(writer)

        def sink(msg: Message) -> None:
            bag_sink(msg)
            if observer is not None:
                observer(msg)

        return run_lockstep(run_config, steps, sink=sink)
