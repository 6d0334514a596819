"""The commands' output files: checked before any work, and the plots they write."""

from __future__ import annotations

import io

from ..atomic import check_distinct, check_output
from ..errors import InvalidInputError


def check_output_files(outputs, inputs) -> None:
    """Refuse, before any work, outputs that cannot be written or would overwrite an input.

    Args:
        outputs: ``(option, path, suffixes)`` of each output file; a path of None (an output
            not asked for) is skipped.
        inputs: ``(option, path)`` of the run's input files.

    Raises:
        InvalidInputError: A bad suffix, an output over an input, two outputs on one file, or
            ``--plot`` without matplotlib; each naming the option.
    """
    for option, path, suffixes in outputs:
        if path is not None:
            check_output(option, path, suffixes, inputs)
    check_distinct((option, path) for option, path, _ in outputs)
    if any(option == "--plot" and path is not None for option, path, _ in outputs):
        pyplot()


def pyplot():
    """matplotlib.pyplot on its file-only backend, or a clear error where it is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InvalidInputError("--plot needs matplotlib: pip install 'pinprbm[plot]'") from None
    return plt


def figure_png(fig) -> bytes:
    """Render a matplotlib figure as PNG bytes and close it."""
    plt = pyplot()
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format="png", dpi=120)
    finally:
        plt.close(fig)
    return buffer.getvalue()

