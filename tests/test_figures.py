"""The reproduction's figures: valid, non-blank PNGs that show what they claim to show."""

import contextlib
import io

import numpy as np
import pytest
from PIL import Image

from rrrr_pin.cli import main
from rrrr_pin.errors import InvalidInput
from rrrr_pin.paper.figures import FIGURES, workspace_png, write_figures


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures") / "new" / "folder"  # created by the command
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
        code = main(["reproduce", "--out", str(out), "--repeats", "1", "--samples", "2000"])
    assert code == 0
    return out


def _pixels(path):
    with Image.open(path) as image:
        assert image.format == "PNG"
        return np.asarray(image.convert("RGB")).astype(int)


@pytest.mark.parametrize("name", FIGURES)
def test_figure_is_a_non_blank_png(folder, name):
    path = folder / name
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    pixels = _pixels(path)
    height, width, _ = pixels.shape
    assert width >= 600 and height >= 600
    assert pixels.std() > 20
    non_white = np.any(pixels < 235, axis=2)
    assert non_white.sum() > 20_000


def _count(pixels, rgb, tol=12):
    return int(np.all(np.abs(pixels - np.array(rgb)) <= tol, axis=2).sum())


def test_convergence_figure_draws_both_methods(folder):
    pixels = _pixels(folder / "convergence.png")
    assert _count(pixels, (0xD6, 0x27, 0x28)) > 2000  # tab:red, the paper's iteration
    assert _count(pixels, (0x1F, 0x77, 0xB4)) > 2000  # tab:blue, the corrected Newton


def test_configurations_figure_draws_eight_red_targets(folder):
    pixels = _pixels(folder / "configurations.png")
    red = (pixels[..., 0] > 200) & (pixels[..., 1] < 60) & (pixels[..., 2] < 60)
    assert red.sum() > 8 * 100  # eight stars of a few hundred pixels each
    # one star in each of the 2 x 4 panels
    height, width = red.shape
    for row in range(2):
        for col in range(4):
            panel = red[row * height // 2:(row + 1) * height // 2, col * width // 4:(col + 1) * width // 4]
            assert panel.sum() > 50, (row, col)


def test_workspace_map_shows_solved_and_unsolved_regions(folder):
    pixels = _pixels(folder / "workspace.png")
    solved = _count(pixels, (0x9E, 0xCA, 0xE1), tol=4)
    failed = _count(pixels, (0xDE, 0x2D, 0x26), tol=4)
    assert solved > 50_000 and failed > 5_000
    assert 0.05 < failed / (solved + failed) < 0.35  # the unsolved part is a minority


def test_bad_resolution_and_missing_folder_are_refused(tmp_path):
    with pytest.raises(InvalidInput, match="resolution"):
        workspace_png(None, resolution=3)
    with pytest.raises(InvalidInput, match="not a directory"):
        write_figures(None, tmp_path / "missing")
