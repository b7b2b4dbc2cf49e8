"""Progress display: a bar on a terminal, sparse lines in logs."""

import io

from tdcflc.progress import SparseProgress, progress_bar


class _Tty(io.StringIO):
    def isatty(self):
        return True


def test_progress_is_sparse_off_a_terminal_and_a_bar_on_one():
    out = io.StringIO()
    with progress_bar(total=1000, desc="runs", unit="run", stream=out) as bar:
        assert isinstance(bar, SparseProgress)
        for _ in range(1000):
            bar.update()
    lines = out.getvalue().splitlines()
    assert len(lines) == 11  # start, 10 % ... 90 %, done
    assert lines[0].startswith("runs: 0/1000") and lines[-1].startswith("runs: 1000/1000")
    assert "\r" not in out.getvalue()
    tty = _Tty()
    bar = progress_bar(total=10, desc="runs", stream=tty)
    assert not isinstance(bar, SparseProgress) and hasattr(bar, "update")
    bar.close()
    quiet = io.StringIO()
    with progress_bar(total=10, disable=True, stream=quiet) as bar:
        bar.update(10)
    assert quiet.getvalue() == ""


def test_postfix_appears_on_the_next_line():
    out = io.StringIO()
    with progress_bar(total=10, desc="PSO", stream=out) as bar:
        bar.set_postfix(best="0.69")
        bar.update(5)
    assert "best=0.69" in out.getvalue().splitlines()[1]
