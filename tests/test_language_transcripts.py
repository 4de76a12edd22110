"""The transcript writer, driven through its lifecycle hooks as the runner calls them."""

from __future__ import annotations

from types import SimpleNamespace

from omegaconf import OmegaConf

import language_scenes as L
from momallm_pipeline.data import Action, EpisodeResult
from momallm_pipeline.hookspecs import LLMReply
from momallm_pipeline_plugins.viz import transcripts as T

SYSTEM = {"role": "system", "content": "You control a robot."}
USER = {"role": "user", "content": "Rooms: [kitchen]. Key sk-transcript-secret-0123456789 must not show."}


def result(**extra) -> EpisodeResult:
    return EpisodeResult(episode_id="e0", scene="handmade", target="mug", seed=0, success=True, spl=0.5,
                         low_level_steps=120, high_level_steps=2, distance_traveled=3.5, object_interactions=1,
                         infeasible_actions=1, shortest_path_length=2.0, termination="done", actions=[],
                         trajectory=[], extra=extra)


def drive(run_dir, transcripts=True):
    T.momallm_run_start(config=OmegaConf.create({"output": {"transcripts": transcripts}}), run_dir=run_dir)
    ep = L.fuzzy_episode()
    T.momallm_episode_start(episode=ep, run_dir=run_dir)
    reply1 = LLMReply("Command: navigate(kitchen, sofa)", "m", 50, 8, latency=1.25)
    T.momallm_llm_call(tag="episode f0 step 1 planner", messages=[SYSTEM, USER], reply=reply1, backend="local")
    bad = Action("navigate", "kitchen", "sofa", invalid_reason="no 'sofa' in kitchen", raw="navigate(kitchen, sofa)")
    T.momallm_step_end(episode=ep, record=L.record(0, bad, "invalid_argument", "no 'sofa' in kitchen", 0, False))
    follow = [SYSTEM, USER, {"role": "assistant", "content": reply1.text},
              {"role": "user", "content": "The command navigate(kitchen, sofa) was not executed."}]
    reply2 = LLMReply("Command: done(kitchen, cereal box)", "m", 70, 9, latency=0.5, cached=True)
    T.momallm_llm_call(tag="episode f0 step 2 planner", messages=follow, reply=reply2, backend="local")
    T.momallm_step_end(episode=ep, record=L.record(1, Action("done", "kitchen", "cereal box", 9, (1.0, 1.0)), "success",
                                                   "the cereal_box has been seen", 0, False))
    T.momallm_llm_call(tag="room classifier", messages=[SYSTEM, USER], reply=reply1, backend="local")  # after the last step
    chosen = {"instance_id": 9, "category": "cereal_box", "room": "kitchen", "source": "named in done()",
              "satisfies_request": True}
    T.momallm_episode_end(episode=ep, result=result(chosen_object=chosen, llm_calls=2, llm_prompt_tokens=120,
                                                    llm_completion_tokens=17), run_dir=run_dir)
    return run_dir / "transcript_f0.md"


def test_transcript_has_every_prompt_reply_action_and_outcome(tmp_path):
    text = drive(tmp_path).read_text()
    assert text.startswith("# Transcript of episode f0\n")
    assert "- task: Find me something for breakfast." in text
    assert text.index("## Step 1") < text.index("Command: navigate(kitchen, sofa)") < text.index("## Step 2")
    assert "local / m: 50 prompt + 8 completion tokens, 1.25 s" in text
    assert "`navigate(kitchen, sofa)`\n\nnot executable: no 'sofa' in kitchen" in text
    assert "invalid_argument: no 'sofa' in kitchen (0 low-level steps" in text
    # the continued conversation shows only what is new, and says it continued
    step2 = text.split("## Step 2")[1].split("## Step 3")[0]
    assert "from the cache, conversation continued" in step2
    assert "You control a robot." not in step2 and "Rooms: [kitchen]" not in step2
    assert "The command navigate(kitchen, sofa) was not executed." in step2
    assert "`done(kitchen, cereal box)` -> object 9 at (1.00, 1.00)" in step2
    assert "## Step 3" in text and "### LLM call: room classifier" in text
    assert "**system**: as shown in step 1" in text  # a repeated system message is referred to
    assert "- chosen object: cereal_box (object 9 in kitchen, named in done(); satisfies the request)" in text
    assert "- LLM calls: 2 (120 prompt + 17 completion tokens)" in text
    assert "sk-transcript-secret" not in text and "[REDACTED]" in text


def test_transcripts_can_be_turned_off(tmp_path):
    assert not drive(tmp_path, transcripts=False).exists()


def test_calls_outside_an_episode_are_ignored(tmp_path):
    T.momallm_run_start(config=OmegaConf.create({"output": {"transcripts": True}}), run_dir=tmp_path)
    T.momallm_llm_call(tag="x", messages=[SYSTEM], reply=LLMReply("hi", "m"), backend="local")
    assert list(tmp_path.iterdir()) == []
