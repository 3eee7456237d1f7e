"""The protocol checker's error type and the collector every check writes its messages into."""

from __future__ import annotations

import difflib
from collections.abc import Iterable

MAX_MESSAGES = 50
"""At most this many messages per file, then a count of the rest (a file of junk is not 600 000 lines)."""


class ProtocolError(Exception):
    """A protocol is invalid. `messages` holds every problem, each `FILE:LINE: field.path: what to fix`."""

    def __init__(self, messages: list[str]) -> None:
        super().__init__("\n".join(messages))
        self.messages = list(messages)


class Report:
    """Collects located messages for one protocol file; identical messages are kept once."""

    def __init__(self, file: str) -> None:
        self.file = file
        self._items: list[tuple[int, str]] = []
        self._seen: set[str] = set()

    def add(self, line: int, path: str, text: str) -> None:
        message = f"{self.file}:{line}: {path}: {text}"
        if message not in self._seen:
            self._seen.add(message)
            self._items.append((line, message))

    @property
    def messages(self) -> list[str]:
        """The messages ordered by line (stable for messages on the same line): at most `MAX_MESSAGES`,
        then one located line counting the rest."""
        ordered = sorted(self._items, key=lambda item: item[0])
        if len(ordered) <= MAX_MESSAGES:
            return [m for _, m in ordered]
        rest = len(ordered) - MAX_MESSAGES
        line = ordered[MAX_MESSAGES][0]
        return [m for _, m in ordered[:MAX_MESSAGES]] + [
            f"{self.file}:{line}: protocol: ... and {rest} more problems from here on (only the first "
            f"{MAX_MESSAGES} are shown); fix these and check again"]

    def __bool__(self) -> bool:
        return bool(self._items)


def did_you_mean(word: str, choices: Iterable[str]) -> str | None:
    """The closest allowed word to a misspelt one, or None."""
    matches = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return matches[0] if matches else None


def one_of(word: str, choices: Iterable[str], what: str) -> str:
    """`'sitting' is not a valid posture; allowed: seated, standing (did you mean 'seated'?)`."""
    allowed = list(choices)
    text = f"{word!r} is not a valid {what}; allowed: {', '.join(allowed)}"
    guess = did_you_mean(word, allowed)
    return f"{text} (did you mean {guess!r}?)" if guess else text
