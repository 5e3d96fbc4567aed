"""The manifest: every committed file under data/ and models/ has a matching entry."""
import json

import pytest

from locolab import manifest, paths


def test_committed_data_matches_manifest():
    problems = manifest.verify()
    assert problems == [], "\n".join(problems)


def _fake_repo(tmp_path):
    (tmp_path / "data" / "exp").mkdir(parents=True)
    (tmp_path / "models" / "mjcf").mkdir(parents=True)
    f = tmp_path / "data" / "exp" / "a.bin"
    f.write_bytes(b"abc")
    (tmp_path / "models" / "mjcf" / "robot.xml").write_text("<mujoco/>")  # a source, not tracked
    return f


def test_record_then_verify_clean(tmp_path):
    f = _fake_repo(tmp_path)
    manifest.record([f], command="python -m locolab regenerate exp", seed=3, config={"k": 1}, root=tmp_path)
    assert manifest.verify(tmp_path) == []
    entry = manifest.load(tmp_path / "data" / "MANIFEST.json")["data/exp/a.bin"]
    assert entry["sha256"] == manifest.sha256(f) and entry["size"] == 3 and entry["seed"] == 3
    assert entry["command"] == "python -m locolab regenerate exp" and entry["config"] == {"k": 1}
    assert entry["locolab_version"] and entry["git_commit"]


def test_verify_catches_changed_file(tmp_path):
    f = _fake_repo(tmp_path)
    manifest.record([f], command="c", seed=0, config={}, root=tmp_path)
    f.write_bytes(b"abd")  # same size, different content
    assert manifest.verify(tmp_path) == ["data/exp/a.bin: sha256 differs from the manifest"]


def test_verify_catches_file_without_entry_and_entry_without_file(tmp_path):
    f = _fake_repo(tmp_path)
    manifest.record([f], command="c", seed=0, config={}, root=tmp_path)
    (tmp_path / "data" / "exp" / "b.bin").write_bytes(b"x")
    f.unlink()
    problems = manifest.verify(tmp_path)
    assert "data/exp/b.bin: no manifest entry" in problems
    assert "data/exp/a.bin: in the manifest but missing on disk" in problems


def test_tracked_files_skip_sources(tmp_path):
    _fake_repo(tmp_path)
    assert manifest.tracked_files(tmp_path) == ["data/exp/a.bin"]


def test_sizes_within_budget():
    # every file under data/ and models/ counts, the manifest too
    files = manifest.tracked_files() + ["data/MANIFEST.json"]
    total = sum((paths.REPO / r).stat().st_size for r in files)
    assert total < 150e6, f"data/ and models/ hold {total / 1e6:.1f} MB (budget 150 MB)"


def test_forget_drops_only_the_prefix(tmp_path):
    f = _fake_repo(tmp_path)
    g = tmp_path / "data" / "other" / "b.bin"
    g.parent.mkdir()
    g.write_bytes(b"b")
    manifest.record([f, g], command="c", seed=0, config={}, root=tmp_path)
    assert manifest.forget("data/exp/", root=tmp_path) == ["data/exp/a.bin"]
    assert list(manifest.load(tmp_path / "data" / "MANIFEST.json")) == ["data/other/b.bin"]


def test_an_experiment_config_is_stored_once_and_loaded_back_in_full(tmp_path):
    f = _fake_repo(tmp_path)
    g = tmp_path / "data" / "exp" / "b.bin"
    g.write_bytes(b"b")
    cfg = {"grid": [1, 2], "name": "x"}
    manifest.record([f], command="c", seed=0, config={"experiment": cfg, "task": {"id": "a"}}, root=tmp_path)
    manifest.record([g], command="c", seed=1, config={"experiment": cfg, "task": {"id": "b"}}, root=tmp_path)
    path = tmp_path / "data" / "MANIFEST.json"
    raw = json.loads(path.read_text())
    assert raw["format"] == 2 and list(raw["experiment_configs"].values()) == [cfg]      # once for both files
    key = next(iter(raw["experiment_configs"]))
    assert {e["config"]["experiment"] for e in raw["files"].values()} == {"@" + key}
    entries = manifest.load(path)
    assert entries["data/exp/b.bin"]["config"] == {"experiment": cfg, "task": {"id": "b"}}
    assert len(path.read_text().splitlines()) == 3 + 1 + 2 + 2 + 2   # one line per config and per entry
    before = path.read_bytes()
    manifest._write(path, entries)
    assert path.read_bytes() == before                               # the same entries, the same bytes
    path.write_text(json.dumps(entries))                             # the older format still loads
    assert manifest.load(path) == entries and manifest.verify(tmp_path) == []
    raw["experiment_configs"] = {}
    path.write_text(json.dumps(raw))
    with pytest.raises(ValueError, match="MANIFEST.json: files/data/exp/a.bin: .*not in experiment_configs"):
        manifest.load(path)


def test_record_many_is_one_record_per_group(tmp_path):
    f = _fake_repo(tmp_path)
    g = tmp_path / "data" / "exp" / "b.bin"
    g.write_bytes(b"b")
    groups = [([f], 1, {"experiment": {"x": 1}, "task": {"id": "a"}}),
              ([g], 2, {"experiment": {"x": 1}, "task": {"id": "b"}})]
    manifest.record_many(groups, command="c", root=tmp_path)
    many = (tmp_path / "data" / "MANIFEST.json").read_bytes()
    (tmp_path / "data" / "MANIFEST.json").unlink()
    for files, seed, config in groups:
        manifest.record(files, command="c", seed=seed, config=config, root=tmp_path)
    assert (tmp_path / "data" / "MANIFEST.json").read_bytes() == many
    assert manifest.load(tmp_path / "data" / "MANIFEST.json")["data/exp/b.bin"]["seed"] == 2
