"""scripts/bench's record_cost section: which recordings it runs and its arithmetic (runs faked)."""
from __future__ import annotations

import pytest

from ssm_bench import graph_run, pipeline
from ssm_common.topics import DEFAULT_TOPICS
from ssm_vehicle_sim.node import LOCAL_TOPICS

#: what each faked recording returns: RTF and graph CPU seconds for 10 sim seconds
FAKE = {'record': (0.8, 20.0), 'no_record': (1.0, 16.0), 'no_image': (0.9, 18.0),
        'plant_only': (0.95, 17.0)}


def _recording(extra: list[str]) -> str:
    if '--no-record' in extra:
        return 'no_record'
    if '--param' not in extra:
        return 'record'
    topics = extra[extra.index('--param') + 1].removeprefix('recorder.topics=[').rstrip(']')
    return {topics: name for name, topics in pipeline.cost_topics().items()}[
        tuple(topics.split(','))]


@pytest.fixture
def runs(monkeypatch):
    calls = []

    def fake_run_graph(out, duration, *, extra=None, threads=False, **_kw):
        name = _recording(list(extra or []))
        assert threads, 'record_cost needs the per-thread CPU (recording_cpu_split)'
        calls.append((out.name, name))
        rtf, cpu = FAKE[name]
        return {'exit_code': 0, 'rtf': rtf, 'sim_s': 10.0, 'wall_s': 10.0 / rtf,
                'launcher_wall_s': 12.0, 'cpu_s': {'graph': cpu}}
    monkeypatch.setattr(graph_run, 'run_graph', fake_run_graph)
    return calls


def test_four_recordings_alternate_and_each_cost_is_against_no_record(tmp_path, runs):
    fig = pipeline.record_cost_figures(tmp_path, 10.0)
    assert runs == [(n, n) for n in pipeline.COST_RECORDINGS]
    pipeline.record_cost_figures(tmp_path, 10.0, flip=True)
    assert runs[4:] == [(n, n) for n in reversed(pipeline.COST_RECORDINGS)]
    # cost = 1/rtf - 1/rtf_no_record: 0.25, 0.111..., 0.0526... s per sim s
    assert fig['cost_s_per_sim_s_record'] == pytest.approx(0.25)
    assert fig['cost_s_per_sim_s_no_image'] == pytest.approx(1 / 0.9 - 1)
    assert not any(k.startswith('share_') for k in fig)  # from the medians, not per run
    assert fig['rtf_ratio'] == pytest.approx(0.8) and fig['rtf_ratio_no_image'] == pytest.approx(0.9)
    assert fig['cpu_ratio'] == pytest.approx(1.6 / 2.0)
    assert fig['recording_cpu_per_sim_s'] == pytest.approx(0.4)


def test_no_image_drops_only_the_camera_frames_and_plant_only_is_the_hand_over():
    topics = pipeline.cost_topics()
    assert set(DEFAULT_TOPICS) - set(topics['no_image']) == {'/ssm/camera/image_raw'}
    assert set(topics['plant_only']) == set(LOCAL_TOPICS)  # all recorded by default
    assert set(topics['plant_only']) <= set(topics['no_image'])


def test_a_failed_run_gives_no_figures(tmp_path, monkeypatch):
    def failing(out, duration, *, extra=None, **_kw):
        ok = _recording(list(extra or [])) != 'no_image'
        return {'exit_code': 0 if ok else 1, 'rtf': 1.0 if ok else None, 'cpu_s': {}}
    monkeypatch.setattr(graph_run, 'run_graph', failing)
    assert pipeline.record_cost_figures(tmp_path, 1.0) is None


def _summary(**medians: float) -> dict:
    return {f'cost_s_per_sim_s_{k}': {'median': v, 'min': v - 0.1, 'max': v + 0.1, 'n': 5}
            for k, v in medians.items()}


def test_shares_come_from_the_median_costs_and_add_up():
    shares = pipeline.record_cost_shares(_summary(record=0.2, no_image=0.12, plant_only=0.07))
    assert shares['share_plant_topics']['median'] == pytest.approx(0.35)
    assert shares['share_images']['median'] == pytest.approx(0.4)
    assert shares['share_other']['median'] == pytest.approx(0.25)
    assert all(s['n'] == 5 and s['min'] == s['max'] == s['median'] for s in shares.values())


def test_recording_that_costs_nothing_gives_no_shares(tmp_path, monkeypatch):
    monkeypatch.setattr(graph_run, 'run_graph', lambda out, duration, **kw: {
        'exit_code': 0, 'rtf': 1.0, 'sim_s': 1.0, 'launcher_wall_s': 2.0, 'cpu_s': {'graph': 1.0}})
    fig = pipeline.record_cost_figures(tmp_path, 1.0)
    assert fig['rtf_ratio'] == 1.0 and fig['cost_s_per_sim_s_record'] == 0.0
    assert pipeline.record_cost_shares(_summary(record=0.0, no_image=0.01, plant_only=0.0)) == {}


def test_recording_cpu_is_split_by_process_and_thread_kind():
    # 10 sim s each; the plant's process hosts the recorder only when recording
    record = {'sim_s': 10.0, 'cpu_threads_s': {
        'vehicle_sim+recorder': {'main': 6.0, 'dds': 1.0, 'bag_flush': 0.5, 'other': 0.1},
        'camera': {'main': 4.0, 'dds': 0.6}, 'controller': {'main': 4.2}}}
    bare = {'sim_s': 10.0, 'cpu_threads_s': {
        'vehicle_sim': {'main': 5.0, 'dds': 0.8, 'other': 0.1},
        'camera': {'main': 4.0, 'dds': 0.5}, 'controller': {'main': 4.0}}}
    split = pipeline.recording_cpu_split(record, bare)
    assert set(split) == {f'recording_cpu_{k}' for k in pipeline.CPU_SPLIT}
    assert split['recording_cpu_plant_main'] == pytest.approx(0.1)
    assert split['recording_cpu_plant_dds'] == pytest.approx(0.02)
    assert split['recording_cpu_plant_bag_flush'] == pytest.approx(0.05)
    assert split['recording_cpu_plant_other'] == pytest.approx(0.0)
    assert split['recording_cpu_other_processes'] == pytest.approx(0.03)
    assert pipeline.recording_cpu_split(record, {'sim_s': 0.0}) == {}


def test_thread_kinds_and_this_process_threads():
    import os
    import threading
    import time

    from ssm_bag.flush_thread import FlushThread
    assert graph_run.thread_kind('python', True) == 'main'
    assert graph_run.thread_kind('dds.shm.7415', False) == 'dds'
    assert graph_run.thread_kind('flush bag_0.mca', False) == 'bag_flush'  # comm: 15 chars
    assert graph_run.thread_kind('camera', False) == 'other'
    # a bag's flush thread, kept busy, is counted under its kind (it names its OS thread)
    stop = threading.Event()
    flusher = FlushThread('flush bag_0.mcap')
    flusher.submit(lambda: [None for _ in iter(stop.is_set, True)])
    deadline = time.monotonic() + 20.0
    try:
        def flush_cpu() -> float:
            return graph_run.by_kind(graph_run._thread_cpu_s(os.getpid())).get('bag_flush', 0.0)
        while flush_cpu() < 0.02:
            assert time.monotonic() < deadline, graph_run._thread_cpu_s(os.getpid())
            time.sleep(0.01)
        seen = graph_run._thread_cpu_s(os.getpid())
    finally:
        stop.set()
        flusher.stop()
    kinds = graph_run.by_kind(graph_run._thread_cpu_s(os.getpid()))
    assert kinds['main'] > 0 and 'bag_flush' not in kinds  # it has ended: no live thread
    assert sum(1 for kind, _ in seen.values() if kind == 'bag_flush') == 1
