"""The terminal progress bar: drawn in place on a terminal, one final line elsewhere."""
import io

from flexarm_nodes.cli.progress_bar import ProgressBar


class Tty(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_render_fills_in_proportion():
    bar = ProgressBar(4, 'ga', width=8, stream=io.StringIO())
    assert bar.render(1, 'best=1') == 'ga [##......] 1/4 best=1'
    assert bar.render(9) == 'ga [########] 4/4'


def test_terminal_redraws_in_place_and_ends_the_line():
    out = Tty()
    bar = ProgressBar(2, width=4, stream=out)
    bar.update(1, 'long note')
    bar.update(2)
    bar.close()
    text = out.getvalue()
    assert text.count('\r') == 3 and text.endswith('[####] 2/2\n')


def test_a_pipe_gets_only_the_final_line():
    out = io.StringIO()
    bar = ProgressBar(3, width=3, stream=out)
    for i in range(4):
        bar.update(i)
    bar.close()
    assert out.getvalue() == '[###] 3/3\n'
