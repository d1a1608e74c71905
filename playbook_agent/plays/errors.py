"""The play language's error: file, line, column and what was expected."""

from __future__ import annotations

__all__ = ["PlayError"]


class PlayError(ValueError):
    """A syntax, name or parameter error in a play or playbook file.

    The message reads ``<source>:<line>:<column>: <what is wrong>`` followed, when the text is known, by the
    offending line and a caret under the column. Lines and columns count from 1.

    Attributes:
        source: File name (or ``"<text>"``).
        line: Line number (1-based), or None when the error is not tied to a place.
        column: Column number (1-based), or None.
        reason: What is wrong and what was expected, without the place.
    """

    def __init__(
        self,
        reason: str,
        source: str = "<text>",
        line: int | None = None,
        column: int | None = None,
        text: str | None = None,
    ) -> None:
        self.source = str(source)
        self.line = line
        self.column = column
        self.reason = reason
        place = self.source
        if line is not None:
            place += f":{line}"
            if column is not None:
                place += f":{column}"
        message = f"{place}: {reason}"
        if text is not None and line is not None:
            lines = text.splitlines()
            if 1 <= line <= len(lines):
                shown = lines[line - 1].rstrip("\r").replace("\t", " ")
                message += f"\n    {shown}"
                if column is not None:
                    message += "\n    " + " " * (column - 1) + "^"
        super().__init__(message)

    def with_note(self, note: str) -> PlayError:
        """The same error with a line of context appended (e.g. where the file was included from)."""
        err = PlayError(self.reason, self.source, self.line, self.column)
        err.args = (f"{self.args[0]}\n  {note}",)
        return err
