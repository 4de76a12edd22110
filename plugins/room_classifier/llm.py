"""room_classifier=llm: open-set room names from an LLM, as in the paper.

One call per step names every room at once from its object list. Rooms are numbered by
position in the prompt (not by room id), so an unchanged set of object lists gives the
same prompt and, through the cache, no call, even after room ids were renumbered. The
reply is parsed line by line (``Room 2: kitchen``), never evaluated; a room the reply
does not name keeps ``fallback_label``. Labels are cleaned and made unique
(``bedroom-1``, ``bedroom-2``). A GBNF grammar of the same shape is passed along, so a
local backend that supports grammars can only answer in that form.
"""

from __future__ import annotations

import logging
import re
from collections import Counter
from dataclasses import dataclass
from typing import Mapping, Sequence

from momallm_pipeline.config import StageConfig
from momallm_pipeline.errors import UserError
from momallm_pipeline.hookspecs import StageImpl, hookimpl

log = logging.getLogger(__name__)

SYSTEM_PROMPT = (
    "You look at the rooms of a home that a robot has partly explored. For each room you "
    "get the objects the robot has seen in it, and you say what kind of room it most "
    "likely is. Use a short common name of one to three words, such as kitchen, bedroom "
    "or hallway. Answer with exactly one line per room in the form 'Room <number>: <name>' "
    "and write nothing else."
)

_LINE = re.compile(r"^\W*room\s*#?\s*(\d+)\W+(.+?)\s*$", re.IGNORECASE)


@dataclass
class LLMClassifierConfig(StageConfig):
    """``fallback_label``: label of a room the reply does not name.
    ``max_objects``: most categories listed per room (the most frequent first), to keep
    prompts short in cluttered rooms. ``use_grammar``: pass a GBNF grammar of the reply
    form to backends that can constrain their output. ``include_doors``: list doors among
    a room's objects."""

    impl: str = "llm"
    fallback_label: str = "room"
    max_objects: int = 30
    use_grammar: bool = True
    include_doors: bool = False


def describe_objects(categories: Sequence[str], max_objects: int) -> str:
    """``[2 chairs, table]``: counts merged, most frequent first, then by name."""
    import inflect

    engine = inflect.engine()
    counts = Counter(c.replace("_", " ") for c in categories)
    parts = []
    for name, n in sorted(counts.items(), key=lambda kv: (-kv[1], kv[0]))[:max_objects]:
        parts.append(name if n == 1 else f"{n} {engine.plural_noun(name)}")
    return "[" + ", ".join(parts) + "]" if parts else "[nothing seen yet]"


def build_messages(object_lists: Sequence[Sequence[str]], max_objects: int) -> list[dict[str, str]]:
    lines = [f"Room {k}: {describe_objects(objs, max_objects)}" for k, objs in enumerate(object_lists, 1)]
    user = "Objects seen in each room:\n" + "\n".join(lines) + "\nName every room, one line each."
    return [{"role": "system", "content": SYSTEM_PROMPT}, {"role": "user", "content": user}]


def reply_grammar(n_rooms: int) -> str:
    """GBNF: exactly ``n_rooms`` lines ``Room k: <one to three words>``. Capitals are
    allowed (and lower-cased when parsed): a model that wants to write "Kitchen" and may
    not would otherwise drop the letter and write "itchen"."""
    lines = [f'line{k} ::= "Room {k}: " name "\\n"' for k in range(1, n_rooms + 1)]
    root = "root ::= " + " ".join(f"line{k}" for k in range(1, n_rooms + 1))
    return "\n".join([root, *lines, "name ::= word (\" \" word)? (\" \" word)?",
                      "word ::= [A-Za-z] [A-Za-z']*"]) + "\n"


def parse_reply(text: str, n_rooms: int) -> dict[int, str]:
    """Room number (1-based) -> raw name, from lines like ``Room 2: kitchen``. Unknown
    numbers and repeated numbers after the first are ignored."""
    out: dict[int, str] = {}
    for line in str(text).splitlines():
        m = _LINE.match(line)
        if not m:
            continue
        k = int(m.group(1))
        if 1 <= k <= n_rooms and k not in out:
            out[k] = m.group(2).strip().strip("\"'`*").strip()
    return out


class LLMRoomClassifier:
    def __init__(self, config, context) -> None:
        self.context = context
        self.fallback = str(config.fallback_label)
        self.max_objects = int(config.max_objects)
        self.use_grammar = bool(config.use_grammar)
        self.include_doors = bool(config.include_doors)
        if self.max_objects < 1:
            raise UserError(f"room_classifier.max_objects: must be >= 1, got {self.max_objects}")
        self._llm = None
        self._cache: dict[str, list[str]] = {}
        self.calls = 0
        self._episode = ""

    def reset(self, episode=None) -> None:
        """Keep the cache: the same object lists deserve the same names in any episode."""
        self._episode = getattr(episode, "episode_id", "") or ""

    @property
    def llm(self):
        if self._llm is None:
            self._llm = self.context.stage("llm")
        return self._llm

    def classify(self, scene_graph) -> Mapping[int, str]:
        from momallm_pipeline_plugins.common.room_labels import clean_label, make_unique, room_categories

        room_ids = sorted(scene_graph.rooms)
        if not room_ids:
            return {}
        lists = [room_categories(scene_graph, rid, self.include_doors) for rid in room_ids]
        messages = build_messages(lists, self.max_objects)
        key = "\n".join(m["content"] for m in messages)
        if key not in self._cache:
            tag = " ".join(p for p in (f"episode {self._episode}" if self._episode else "", "room_classifier") if p)
            grammar = reply_grammar(len(room_ids)) if self.use_grammar else None
            reply = self.llm.complete(messages, grammar=grammar, tag=tag)
            self.calls += 1
            named = parse_reply(reply.text, len(room_ids))
            if len(named) < len(room_ids):
                log.warning("room_classifier=llm: the reply named %d of %d rooms; the others are %r",
                            len(named), len(room_ids), self.fallback)
            self._cache[key] = [clean_label(named.get(k, self.fallback), self.fallback)
                                for k in range(1, len(room_ids) + 1)]
        return make_unique(dict(zip(room_ids, self._cache[key])))


@hookimpl
def momallm_room_classifiers():
    return [StageImpl(name="llm", factory=LLMRoomClassifier, schema=LLMClassifierConfig,
                      description="open-set room names from an LLM, one cached call per changed prompt")]
