"""A one-line terminal progress bar (no dependency): `bar.update(i, note)` redraws
`[#####.....] i/total note` in place on a stream, `bar.close()` ends the line.

For long offline computations run from the command line (the GA's generations). On a
stream that is not a terminal it writes nothing until close(), which prints the final line."""
from __future__ import annotations

import sys
from typing import TextIO


class ProgressBar:
    def __init__(self, total: int, label: str = '', width: int = 30,
                 stream: TextIO | None = None) -> None:
        self.total = max(int(total), 1)
        self.label, self.width = label, int(width)
        self.stream = sys.stderr if stream is None else stream
        self._tty = bool(getattr(self.stream, 'isatty', lambda: False)())
        self._line = ''

    def render(self, done: int, note: str = '') -> str:
        done = min(max(int(done), 0), self.total)
        fill = round(self.width * done / self.total)
        bar = '#' * fill + '.' * (self.width - fill)
        head = f'{self.label} ' if self.label else ''
        return f'{head}[{bar}] {done}/{self.total} {note}'.rstrip()

    def update(self, done: int, note: str = '') -> None:
        line = self.render(done, note)
        if self._tty:
            pad = ' ' * max(len(self._line) - len(line), 0)
            self.stream.write('\r' + line + pad)
            self.stream.flush()
        self._line = line

    def close(self) -> None:
        if self._line:
            self.stream.write(('\r' if self._tty else '') + self._line + '\n')
            self.stream.flush()
        self._line = ''
