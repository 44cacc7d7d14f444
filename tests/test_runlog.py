"""MCAP run logs: exact round trip, robustness, bad input, interoperability, size."""

from __future__ import annotations

import json
import os
from pathlib import Path

import fcgrasp
import fcgrasp.api
import fcgrasp.pipeline
import fcgrasp.plan
import fcgrasp.runlog as runlog
import numpy as np
import pytest
from fcgrasp._cli import main
from fcgrasp.runlog import RunLogWriter, read_run, read_run_log
from fcgrasp.runlog._schema import _jsonable
from mcap.reader import make_reader
from mcap.writer import Writer

SMALL = {"name": "small", "contacts": {"count": 24}}


def same_array(a: np.ndarray | None, b: np.ndarray | None) -> bool:
    """Equal dtype, shape and bytes (bit for bit, so -0.0 and 0.0 differ)."""
    if a is None or b is None:
        return a is None and b is None
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


def assert_same_run(got: fcgrasp.RunResult, want: fcgrasp.RunResult) -> None:
    assert got.config == _jsonable(want.config)
    c, w = got.contacts, want.contacts
    assert same_array(c.points, w.points) and same_array(c.normals, w.normals)
    assert len(c.outline) == len(w.outline)
    assert all(same_array(a, b) for a, b in zip(c.outline, w.outline, strict=True))
    assert dict(c.meta) == _jsonable(dict(w.meta))
    assert same_array(got.fans.wrenches, want.fans.wrenches)
    assert got.fans.friction == want.fans.friction
    assert got.fans.contacts is not None
    g, h = got.grasps, want.grasps
    assert same_array(g.triples, h.triples) and g.n == h.n
    assert same_array(g.scores, h.scores) and same_array(g.pairs, h.pairs)
    assert dict(g.stats) == _jsonable(dict(h.stats))
    assert same_array(got.top, want.top)
    assert dict(got.timings) == dict(want.timings)


def test_run_round_trips_exactly(tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    result = fcgrasp.run_pipeline(SMALL, out=str(out))
    assert result.log_path == str(out) and len(result.grasps) > 0
    back = fcgrasp.read_run(out)
    assert_same_run(back, result)
    assert back.log_path == str(out)
    assert os.listdir(tmp_path) == ["run.mcap"]  # no temporary file left


def test_writer_round_trips_pairs_numpy_stats_and_chunks(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(runlog._writer, "CHUNK_ROWS", 7)  # several chunks per array
    rng = np.random.default_rng(3)
    n = 30
    contacts = fcgrasp.Contacts(rng.normal(size=(n, 2)), rng.normal(size=(n, 2)))
    built = fcgrasp.api.build_fans_for(contacts, 0.25)
    fans = fcgrasp.Fans(built.wrenches, built.friction)  # raw wrenches: no contacts attached
    triples = np.array([t for t in np.ndindex(n, n, n) if t[0] < t[1] < t[2]][:50])
    scores = rng.normal(size=len(triples))
    scores[0] = -0.0
    pairs = np.array([[0, 3], [2, 9], [4, 29]] * 1)
    stats = {"count": np.int64(50), "ratio": np.float32(0.5), "times": np.arange(3.0)}
    grasps = fcgrasp.Grasps(triples, n=n, scores=scores, pairs=pairs, stats=stats)
    w = RunLogWriter(tmp_path / "x.mcap")
    w.log_run_info({"name": "x"}, "x")
    w.log_stage("contacts", contacts, 0.1)
    w.log_stage("fans", fans, 0.2)
    w.log_stage("closure", grasps.replace(scores=None), 0.3)
    w.log_stage("rank", scores, 0.4)
    w.log_top(np.array([3, 1, 2]))
    w.finish()
    log = read_run_log(tmp_path / "x.mcap")
    assert log.status == "finished" and log.fans.contacts is None
    assert log.contacts.outline is None
    g = log.grasps
    assert same_array(g.triples, grasps.triples) and same_array(g.pairs, grasps.pairs)
    assert same_array(g.scores, grasps.scores) and g.n == n
    assert dict(g.stats) == {"count": 50, "ratio": 0.5, "times": [0.0, 1.0, 2.0]}
    assert same_array(log.top, np.array([3, 1, 2]))
    assert log.fans.friction == fcgrasp.Friction.parse(0.25)


def test_a_format_1_log_is_refused_in_one_line(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(runlog._writer, "FORMAT_VERSION", 1)
    w = RunLogWriter(tmp_path / "old.mcap")
    w.log_run_info({}, "old")
    w.finish()
    monkeypatch.undo()
    with pytest.raises(fcgrasp.InputError) as e:
        read_run_log(tmp_path / "old.mcap")
    msg = str(e.value)
    assert msg == (
        f"{tmp_path / 'old.mcap'}: log format version 1 is older than this fcgrasp reads "
        "(2 to 4); run the config again with this fcgrasp"
    )


def test_a_newer_format_is_refused_and_format_2_is_read(tmp_path, monkeypatch) -> None:
    monkeypatch.setattr(runlog._writer, "FORMAT_VERSION", 5)
    w = RunLogWriter(tmp_path / "new.mcap")
    w.log_run_info({}, "new")
    w.finish()
    monkeypatch.undo()
    with pytest.raises(fcgrasp.InputError, match="version 5 is newer than this fcgrasp reads"):
        read_run_log(tmp_path / "new.mcap")
    # a log written by fcgrasp before the /foxglove/* channels (format 2), kept in tests/data
    old = read_run(Path(__file__).parent / "data" / "runlog-format2.mcap")
    assert old.config["name"] == "format2" and len(old.contacts) == 12
    assert len(old.grasps) > 0 and len(old.grasps.scores) == len(old.grasps)
    again = fcgrasp.run_pipeline(old.config)  # the same run today: the same record
    assert same_array(again.grasps.triples, old.grasps.triples)
    assert same_array(again.grasps.scores, old.grasps.scores)


def test_existing_log_is_not_overwritten_without_force(tmp_path: Path) -> None:
    out = tmp_path / "run.mcap"
    out.write_bytes(b"precious")
    with pytest.raises(fcgrasp.FcgraspError, match="exists.*--force"):
        fcgrasp.run_pipeline(SMALL, out=str(out))
    assert out.read_bytes() == b"precious"
    fcgrasp.run_pipeline(SMALL, out=str(out), force=True)
    assert len(read_run(out).grasps) > 0


def test_failed_run_leaves_valid_partial_log(tmp_path, monkeypatch, capsys) -> None:
    def broken(*args, **kwargs):
        raise RuntimeError("metric exploded")

    monkeypatch.setattr(fcgrasp.pipeline, "score_grasps", broken)
    out = tmp_path / "run.mcap"
    with pytest.raises(fcgrasp.RunFailed, match="exploded") as e:
        fcgrasp.run_pipeline(SMALL, out=str(out))
    assert isinstance(e.value.cause, RuntimeError) and e.value.stage == "rank"
    assert e.value.log_path == str(out) and e.value.files == (str(out),)
    assert os.listdir(tmp_path) == ["run.mcap"]
    log = read_run_log(out)
    assert log.status == "failed" and log.failed_stage == "rank"
    assert "exploded" in log.error
    assert log.grasps is not None and log.grasps.scores is None and log.top is None
    assert list(log.stages) == ["object", "contacts", "fans", "closure"]
    with pytest.raises(fcgrasp.InputError, match="failed at stage rank"):
        read_run(out)


def test_log_that_cannot_be_completed_leaves_nothing(tmp_path, monkeypatch) -> None:
    def no_disk(fd):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(runlog._writer.os, "fsync", no_disk)
    res = fcgrasp.run_pipeline(SMALL, out=str(tmp_path / "run.mcap"))
    assert res.log_path is None and res.files == ()
    assert res.failures == (  # the OS error names the file it could not write
        "plugin 'builtin_mcap_log' (fcgrasp 0.1.0): fcgrasp_run_finished raised OSError: "
        f"[Errno 28] No space left on device: '{tmp_path / 'run.mcap'}'",
    )
    assert os.listdir(tmp_path) == []


def test_python_api_without_out_writes_nothing(tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert fcgrasp.run_pipeline(SMALL).log_path is None
    assert os.listdir(tmp_path) == []


def _other_program_mcap(path: Path) -> None:
    with open(path, "wb") as f:
        w = Writer(f)
        w.start(profile="ros2", library="someone-else 1.0")
        sid = w.register_schema("std_msgs/String", "jsonschema", b"{}")
        cid = w.register_channel("/chatter", "json", sid)
        w.add_message(cid, 1, b'{"data": "hi"}', 1)
        w.finish()


def test_bad_input_gives_clear_errors(tmp_path: Path) -> None:
    good = tmp_path / "good.mcap"
    fcgrasp.run_pipeline(SMALL, out=str(good))
    text = tmp_path / "notes.mcap"
    text.write_text("just some text, not an MCAP file\n" * 10)
    truncated = tmp_path / "truncated.mcap"
    truncated.write_bytes(good.read_bytes()[: good.stat().st_size // 2])
    damaged = tmp_path / "damaged.mcap"
    data = bytearray(good.read_bytes())
    data[40:80] = b"\xff" * 40  # inside the first records; both magics intact
    damaged.write_bytes(bytes(data))
    empty = tmp_path / "empty.mcap"
    empty.write_bytes(b"")
    other = tmp_path / "other.mcap"
    _other_program_mcap(other)
    cases = {
        text: "not an MCAP file",
        truncated: "truncated MCAP",
        damaged: "corrupt MCAP",
        empty: "not an MCAP file",
        other: "not an fcgrasp run log",
        tmp_path / "missing.mcap": "not found",
    }
    for path, msg in cases.items():
        with pytest.raises(fcgrasp.InputError, match=msg) as err:
            read_run(path)
        assert str(path) in str(err.value)


def test_generic_mcap_reader_decodes_every_channel_from_embedded_schemas(tmp_path) -> None:
    from mcap_protobuf.decoder import DecoderFactory

    out = tmp_path / "run.mcap"
    result = fcgrasp.run_pipeline(SMALL, out=str(out))
    topics: dict[str, list] = {}
    with open(out, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "fcgrasp"
        for schema, channel, message in reader.iter_messages():
            if channel.topic.startswith("/foxglove/"):  # tests/test_foxglove_channels.py
                continue
            assert channel.topic in runlog.TOPICS
            enc, name = runlog.TOPICS[channel.topic]
            assert channel.message_encoding == enc and schema.name == name
            if enc == "json":
                assert schema.encoding == "jsonschema"
                topics.setdefault(channel.topic, []).append(json.loads(message.data))
        f.seek(0)
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _s, _c, _m, decoded in reader.iter_decoded_messages(topics=["/fcgrasp/grasps"]):
            ijk = np.array(decoded.ijk).reshape(-1, 3)
    assert set(topics) == {"/fcgrasp/run", "/fcgrasp/stage", "/fcgrasp/status"}
    assert np.array_equal(ijk, result.grasps.triples)
    assert [s["stage"] for s in topics["/fcgrasp/stage"]] == list(fcgrasp.plan.STAGES)


def raw_array_bytes(result: fcgrasp.RunResult) -> int:
    g, c = result.grasps, result.contacts
    arrays = [c.points, c.normals, *c.outline, result.fans.wrenches, g.triples, result.top]
    arrays += [a for a in (g.scores, g.pairs) if a is not None]
    return sum(a.nbytes for a in arrays)


def test_default_run_file_within_twice_raw_array_size(tmp_path: Path) -> None:
    out = tmp_path / "default.mcap"
    result = fcgrasp.run_pipeline(out=str(out))
    size = out.stat().st_size
    assert size <= 2 * raw_array_bytes(result)
    # the /foxglove/* channels (their messages and schema records, uncompressed) cost at
    # most 10 % of the default run's log
    foxglove = 0
    with open(out, "rb") as f:
        for _schema, channel, message in make_reader(f).iter_messages():
            if channel.topic.startswith("/foxglove/"):
                foxglove += len(message.data)
        f.seek(0)
        summary = make_reader(f).get_summary()
    foxglove += sum(len(s.data) for s in summary.schemas.values() if s.name.startswith("foxglove."))
    assert 0 < foxglove <= 0.10 * size, (foxglove, size)


def test_cli_run_logs_by_default_and_respects_force(tmp_path, monkeypatch, capsys) -> None:
    monkeypatch.chdir(tmp_path)
    cfg = tmp_path / "small.yaml"
    cfg.write_text("contacts: {count: 12}\n")
    assert main(["run", str(cfg), "--quiet"]) == 0
    (log,) = (tmp_path / "runs").glob("small-*.mcap")
    assert f"log: {log.relative_to(tmp_path)}" in capsys.readouterr().out
    assert read_run(log).config["name"] == "small"
    out = tmp_path / "chosen.mcap"
    assert main(["run", str(cfg), "--quiet", "--out", str(out)]) == 0
    before = out.read_bytes()
    assert main(["run", str(cfg), "--quiet", "--out", str(out)]) == 2
    assert "exists" in capsys.readouterr().err and out.read_bytes() == before
    assert main(["run", str(cfg), "--quiet", "--out", str(out), "--force"]) == 0


def test_log_format_doc_names_every_channel_schema_and_field() -> None:
    doc = (Path(__file__).parents[1] / "docs" / "log-format.md").read_text()
    for topic, (encoding, schema) in runlog.TOPICS.items():
        assert f"| `{topic}` | {encoding} | `{schema}` |" in doc
    from fcgrasp.runlog._schema import proto_text

    block = doc.split("```proto\n", 1)[1].split("```", 1)[0]
    assert block == proto_text()  # generated from the one table: python -m fcgrasp.runlog._schema
    for message, fields in runlog._PB_MESSAGES.items():
        assert f"message {message} {{" in doc
        for name, number, *_ in fields:
            assert f" {name} = {number};" in doc, (message, name)
    for schema in runlog._JSON_SCHEMAS:
        assert f'"{schema}"' in doc
    from fcgrasp.runlog._foxglove import FOXGLOVE_TOPICS

    for topic, cls in FOXGLOVE_TOPICS.items():
        assert f"| `{topic}` | `{cls.DESCRIPTOR.full_name}` |" in doc
