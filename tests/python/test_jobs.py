"""A training job from Python: submitted, watched to its end, its result a new version."""

import pytest

import flocke


def test_a_job_is_watched_to_its_end_and_its_result_is_the_brains_new_head(client):
    client.create_brain("trainee")
    base = client.brain("trainee").head.id
    job = client.submit("trainee", steps=600, seed=2)
    progress = list(client.watch(job.id, timeout_s=120))
    assert progress, "no progress came"
    assert [p.job_id for p in progress] == [job.id] * len(progress)
    steps = [p.step for p in progress]
    assert steps == sorted(steps)
    done = client.job(job.id)
    assert done.status == "succeeded", done.error
    assert done.result_version and done.result_version != base
    assert client.brain("trainee").head.id == done.result_version
    assert client.pull("trainee").counters.total_steps >= 600


def test_a_cancelled_job_ends_its_watch_cancelled(client):
    client.create_brain("quitter")
    job = client.submit("quitter", steps=2_000_000)
    client.cancel(job.id)
    for _ in client.watch(job.id, timeout_s=60):
        pass
    assert client.job(job.id).status == "cancelled"


def test_a_job_for_an_unknown_scene_is_refused(client):
    client.create_brain("lost")
    with pytest.raises(flocke.InvalidArgument, match="scene"):
        client.submit("lost", steps=100, scene="moon")
