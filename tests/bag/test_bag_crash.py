"""Crash safety: a recorder killed mid-run leaves a bag that reindex makes whole.

What is readable *before* recovery (asserted below): metadata.yaml, as of the
last flush; ``BagReader(recover=True)`` and mcap's linear ``StreamReader``
(which reads every record, then raises EndOfFile where the file stops).  Not
readable before recovery: ``rosbags.rosbag2.Reader`` (it needs the closing
magic), ``mcap.reader.make_reader(...).iter_messages`` (it needs the footer)
and ``BagReader`` without ``recover`` (BagTruncatedError).
"""

from __future__ import annotations

import io
import os
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
from mcap.exceptions import EndOfFile, McapError
from mcap.reader import make_reader
from mcap.records import Chunk, Message
from mcap.stream_reader import StreamReader, breakup_chunk
from rosbags.rosbag2 import Reader as RosbagsReader
from rosbags.rosbag2.errors import ReaderError

from fg_nodes.bag import BagReader, BagTruncatedError, BagWriter, reindex
from fg_nodes.bag.metadata import load_metadata

CHILD = Path(__file__).with_name("bag_payloads.py")


def _start(bag: Path, flush_period_s: float, n: int, mode: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, str(CHILD), str(bag), str(flush_period_s), str(n), mode],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _wait_for(proc: subprocess.Popen[str], word: str, at_least: int) -> int:
    assert proc.stdout is not None
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            err = proc.stderr.read() if proc.stderr else ""
            raise AssertionError(f"writer process ended early: {err}")
        key, _, value = line.partition(" ")
        if key == word and int(value) >= at_least:
            return int(value)
    raise AssertionError("writer process did not report in time")


def _kill(proc: subprocess.Popen[str]) -> None:
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
    assert proc.returncode == -signal.SIGKILL
    for stream in (proc.stdout, proc.stderr):
        if stream is not None:
            stream.close()


def _check_recovered(bag: Path, payloads: ModuleType, n: int) -> None:
    """After reindex: every reader sees exactly the first n expected messages."""
    expected = payloads.stream(n // 2 + 1)[:n]
    with RosbagsReader(bag) as r:
        got = [(c.topic, bytes(d), t) for c, t, d in r.messages()]
        assert r.message_count == n
    assert got == expected
    with open(bag / "bag_0.mcap", "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        assert [(c.topic, m.data, m.log_time) for _s, c, m in reader.iter_messages()] == expected
        meta = list(reader.iter_metadata())
    assert meta[-1].name == "rosbag2"
    info = BagReader(bag).info()
    assert info.message_count == n and not info.recovered
    assert load_metadata(bag).message_count == n


def test_sigkill_then_reindex(tmp_path: Path, payloads: ModuleType) -> None:
    bag = tmp_path / "bag"
    proc = _start(bag, 0.01, 1005, "hold")  # flush every 10 ms of log time = 10 messages
    try:
        assert _wait_for(proc, "READY", 1005) == 1005
    finally:
        _kill(proc)

    # before recovery
    flushed = load_metadata(bag).message_count
    with pytest.raises(BagTruncatedError, match="truncated"):
        BagReader(bag)
    with pytest.raises(ReaderError), RosbagsReader(bag) as r:
        list(r.messages())
    with open(bag / "bag_0.mcap", "rb") as fh, pytest.raises(McapError):
        list(make_reader(fh).iter_messages())
    linear = 0
    with open(bag / "bag_0.mcap", "rb") as fh, pytest.raises(EndOfFile):
        for rec in StreamReader(fh).records:
            linear += isinstance(rec, Message)
    recovered = [(m.topic, m.data, m.log_time_ns) for m in BagReader(bag, recover=True)]
    n = len(recovered)
    assert recovered == payloads.stream(n // 2 + 1)[:n]
    assert linear == n
    assert flushed <= n <= 1005
    assert 1005 - n <= 11  # at most the last flush period (10 messages) is lost

    result = reindex(bag)
    assert result.rebuilt_files == (bag / "bag_0.mcap",)
    assert result.metadata.message_count == n
    assert "without a footer" in result.problems[0]
    _check_recovered(bag, payloads, n)
    # a second reindex finds the bag whole and changes nothing
    before = (bag / "bag_0.mcap").read_bytes()
    again = reindex(bag)
    assert again.rebuilt_files == () and again.metadata.message_count == n
    assert (bag / "bag_0.mcap").read_bytes() == before


@pytest.mark.slow
def test_sigkill_at_an_arbitrary_moment(tmp_path: Path, payloads: ModuleType) -> None:
    bag = tmp_path / "bag"
    proc = _start(bag, 0.004, 1, "run")
    try:
        seen = _wait_for(proc, "WROTE", 3000)
    finally:
        _kill(proc)
    result = reindex(bag)
    n = result.metadata.message_count
    assert n >= seen - 5  # flushed every 4 ms = 4 messages; the child may have gone on
    _check_recovered(bag, payloads, n)


def _messages_before(raw: bytes, cut: int) -> int:
    """Messages of the chunks that end at or before byte ``cut`` of a complete file."""
    reader = make_reader(io.BytesIO(raw))
    summary = reader.get_summary()
    assert summary is not None
    count = 0
    for ci in summary.chunk_indexes:
        if ci.chunk_start_offset + ci.chunk_length <= cut:
            fh = io.BytesIO(raw)
            fh.seek(ci.chunk_start_offset)
            chunk = next(r for r in StreamReader(fh, skip_magic=True, emit_chunks=True).records)
            assert isinstance(chunk, Chunk)
            count += sum(isinstance(r, Message) for r in breakup_chunk(chunk))
    return count


def _source_bag(
    tmp_path: Path, payloads: ModuleType, count: int, chunk_size: int, compression: str
) -> tuple[Path, list[Any], bytes]:
    """A complete bag of ``count`` payload pairs, its messages and its MCAP file's bytes."""
    src = tmp_path / "src" / "bag"
    src.parent.mkdir()
    msgs = payloads.stream(count)
    with BagWriter(src, chunk_size=chunk_size, compression=compression) as w:
        payloads.add_topics(w)
        for topic, data, ns in msgs:
            w.write(topic, data, ns)
    return src, msgs, (src / "bag_0.mcap").read_bytes()


def _cut_and_reindex(src: Path, raw: bytes, cut: int, bag: Path) -> tuple[Path, int]:
    """A copy of ``src`` cut at byte ``cut``, reindexed: it and its message count, which must
    be the messages of the chunks before the cut."""
    shutil.copytree(src, bag)
    (bag / "bag_0.mcap").write_bytes(raw[:cut])
    n = reindex(bag).metadata.message_count
    assert n == _messages_before(raw, cut), f"cut at byte {cut}"
    return bag, n


def test_truncation_anywhere_recovers_every_whole_chunk(
    tmp_path: Path, payloads: ModuleType
) -> None:
    src, msgs, raw = _source_bag(tmp_path, payloads, 150, 3000, "lz4")
    rng = random.Random(20261214)
    cuts = [*sorted(rng.randrange(16, len(raw) - 1) for _ in range(12)), len(raw) - 30]
    for k, cut in enumerate(cuts):
        bag, n = _cut_and_reindex(src, raw, cut, tmp_path / f"cut{k}" / "bag")
        assert [(m.topic, m.data, m.log_time_ns) for m in BagReader(bag)] == msgs[:n]
    # a cut inside the summary section keeps every message
    assert n == len(msgs)


def test_reindex_without_metadata_yaml(tmp_path: Path, payloads: ModuleType) -> None:
    bag = tmp_path / "bag"
    msgs = payloads.stream(30)
    with BagWriter(bag, custom_data={"run": "7"}) as w:
        payloads.add_topics(w)
        for topic, data, ns in msgs:
            w.write(topic, data, ns)
    original = load_metadata(bag)
    (bag / "metadata.yaml").unlink()
    raw = (bag / "bag_0.mcap").read_bytes()
    (bag / "bag_0.mcap").write_bytes(raw[: len(raw) - 100])  # lose footer and summary
    result = reindex(bag)
    rebuilt = result.metadata
    assert rebuilt.message_count == 60
    assert rebuilt.topics == original.topics  # QoS, hash, type from the MCAP channels
    assert rebuilt.ros_distro == "jazzy" and rebuilt.custom_data == {"run": "7"}
    assert [m.data for m in BagReader(bag)] == [d for _t, d, _n in msgs]


def test_reindex_without_metadata_keeps_the_custom_data(tmp_path: Path) -> None:
    """metadata.yaml lost from a whole bag: the MCAP file's own rosbag2 record has it."""
    bag = tmp_path / "whole"
    w = BagWriter(bag, custom_data={"experiment": "alignment_nac", "recorder": "fg_nodes"})
    w.close()
    (bag / "metadata.yaml").unlink()
    reindex(bag)
    md = load_metadata(bag)
    assert md.custom_data == {"experiment": "alignment_nac", "recorder": "fg_nodes"}
    assert md.ros_distro == "jazzy"


def _records(raw: bytes) -> list[tuple[int, int, int]]:
    """(opcode, start, end) of every record of a complete MCAP file, read from its bytes."""
    out = []
    i = 8  # after the leading magic
    while i + 9 <= len(raw) - 8:
        opcode = raw[i]
        length = int.from_bytes(raw[i + 1 : i + 9], "little")
        out.append((opcode, i, i + 9 + length))
        i += 9 + length
    return out


def test_a_cut_inside_every_record_type_is_repaired_for_every_reader(
    tmp_path: Path, payloads: ModuleType
) -> None:
    """A bag cut in the middle of a record of each kind the writer emits (header, schema,
    channel, chunk, message index, metadata, the summary's records, the footer) and at the
    first and last byte of each such record: after reindex, rosbags, mcap (CRCs checked)
    and BagReader all read the messages of the chunks before the cut."""
    src, msgs, raw = _source_bag(tmp_path, payloads, 60, 2000, "zstd")
    records = _records(raw)
    kinds = sorted({op for op, _, _ in records})
    assert {0x01, 0x03, 0x04, 0x06, 0x07, 0x08, 0x0C, 0x0E} <= set(kinds)  # hdr..metadata
    cuts = set()
    for op in kinds:
        of_kind = [(s, e) for o, s, e in records if o == op]
        for start, end in (of_kind[0], of_kind[-1]):
            cuts |= {start + 1, (start + end) // 2, end - 1}
    for k, cut in enumerate(sorted(cuts)):
        bag, n = _cut_and_reindex(src, raw, cut, tmp_path / f"cut{k}" / "bag")
        _check_recovered_prefix(bag, msgs, n)


def _check_recovered_prefix(bag: Path, expected_all: list[Any], n: int) -> None:
    expected = expected_all[:n]
    with RosbagsReader(bag) as r:
        assert [(c.topic, bytes(d), t) for c, t, d in r.messages()] == expected
    with open(bag / "bag_0.mcap", "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        assert [(c.topic, m.data, m.log_time) for _s, c, m in reader.iter_messages()] == expected
    assert [(m.topic, m.data, m.log_time_ns) for m in BagReader(bag)] == expected
