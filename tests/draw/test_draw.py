"""Pictures of robots (issue #20): `kinegen draw`, `animate`, `view` for a serial arm, the
Gough–Stewart platform and the 3-RRR. Images are rendered (Agg) and checked: not blank, the axis
labels carry units, and the drawn geometry is the robot's (checked against the NumPy reference
and the model's own dimensions, not against the drawing code)."""
import dataclasses

import numpy as np
import pytest

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg", force=True)
import matplotlib.image  # noqa: E402
from PIL import Image  # noqa: E402

import kinegen  # noqa: E402
from kinegen import draw  # noqa: E402
from kinegen.cli import main  # noqa: E402
from kinegen.kind import KINDS, kind_of  # noqa: E402
from kinegen.model import numeric_chain  # noqa: E402
from kinegen.reference import kinematics as rk  # noqa: E402
from kinegen.reference import parallel  # noqa: E402
from kinegen.stewart import pose_from_euler  # noqa: E402


@pytest.fixture(scope="module")
def puma():
    return kinegen.load("puma560", kernels=["fk", "link_transforms", "points"])


def _lines(fig, label):
    return [line for ax in fig.axes for line in ax.get_lines() if line.get_label() == label]


def _xyz(line):
    """The data of a line as (k, 3) (a 3-D line's get_data() is its projection once drawn)."""
    if hasattr(line, "get_data_3d"):
        return np.column_stack(line.get_data_3d())
    x, y = line.get_data()
    return np.column_stack([x, y, np.zeros_like(x)])


def _not_blank(path):
    img = matplotlib.image.imread(path)[..., :3]
    ink = (img.min(axis=-1) < 0.6).mean()  # pixels clearly darker than the white background
    assert img.shape[0] >= 400 and img.shape[1] >= 400 and ink > 0.01, ink


def test_serial_arm_picture_is_the_reference_pose(puma, tmp_path):
    q = np.radians([10, -40, 30, 20, 40, 10])
    fig = draw.draw(puma, q, tmp_path / "arm.png")
    _not_blank(tmp_path / "arm.png")
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel(), ax.get_zlabel()) == ("x [m]", "y [m]", "z [m]")
    assert "q2 = -40.0°" in ax.get_title()
    chain = numeric_chain(puma.robot)
    links = _xyz(_lines(fig, "links")[0])
    tool = _xyz(_lines(fig, "tool")[0])
    # every link frame origin of the reference is a vertex of the drawn chain; the tool ends at fk
    origins = np.array([T[:3, 3] for T in rk.link_transforms(chain, q)])
    assert all(np.abs(links - o).max(axis=1).min() < 1e-12 for o in origins)
    assert np.abs(tool[-1] - rk.fk(chain, q)[:3, 3]).max() < 1e-12
    # equal axes: one cube
    spans = [np.diff(lim)[0] for lim in (ax.get_xlim(), ax.get_ylim(), ax.get_zlim())]
    assert np.ptp(spans) < 1e-9 * spans[0]
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert {"links", "joint axes", "points of interest"} <= set(labels)
    assert sorted(t.get_text().strip() for t in ax.texts) == sorted(puma.point_names)


def test_platform_and_planar_pictures(tmp_path):
    p = kinegen.robot("tssm_merlet")
    X = np.array([1.0, -2.0, 42.0, *np.radians([5, 10, -5])])
    fig = draw.draw(p, X, tmp_path / "platform.png")
    _not_blank(tmp_path / "platform.png")
    assert fig.axes[0].get_zlabel() == "z [cm]"
    legs = [_xyz(line) for line in fig.axes[0].get_lines() if line.get_label() == "legs"
            or line.get_label().startswith("_leg")]
    lengths = sorted(np.linalg.norm(seg[1] - seg[0]) for seg in legs)
    expected = sorted(parallel.leg_lengths(p.base, p.platform, pose_from_euler(X)))
    assert np.allclose(lengths, expected, atol=1e-9)

    r = kinegen.robot("planar3rrr")
    fig = draw.draw(r, None, tmp_path / "rrr.png")
    _not_blank(tmp_path / "rrr.png")
    ax = fig.axes[0]
    assert (ax.get_xlabel(), ax.get_ylabel()) == ("x [m]", "y [m]") and not hasattr(ax, "get_zlim")
    legs = [line for line in ax.get_lines() if line.get_label() == "legs" or line.get_label().startswith("_leg")]
    assert len(legs) == 3
    n = r.numbers
    for line in legs:  # base pivot, elbow, platform vertex: the loop closes with the file's link lengths
        pts = np.column_stack(line.get_data())
        assert np.allclose(np.linalg.norm(np.diff(pts, axis=0), axis=1), [n["L1"], n["L2"]], atol=1e-9)


def test_the_three_kinds_give_skeletons_and_others_are_refused(monkeypatch):
    for name in ("puma560", "tssm_merlet", "planar3rrr"):
        model = kinegen.robot(name)
        kind = kind_of(model)
        coords = kind.coordinates(model)
        assert kind.skeleton is not None and all(c.lower <= c.default <= c.upper for c in coords)
        sk = kind.skeleton(model, [c.default for c in coords])
        assert len(sk) == 1 and sk[0].unit == model.length_unit and sk[0].segments
    serial = KINDS["serial"]
    monkeypatch.setitem(KINDS, "serial", dataclasses.replace(serial, skeleton=None))
    with pytest.raises(ValueError, match="cannot be drawn"):
        draw.draw("puma560")


def test_animation_of_a_planned_motion(tmp_path, capsys):
    csv = tmp_path / "plan.csv"
    assert main(["plan", "puma560_report", "--from", "-35", "-85", "0", "0", "0", "0", "--to", "-0.15", "0.4", "0.1",
                 "0", "90", "0", "--samples", "24", "--csv", str(csv)]) == 0
    gif = tmp_path / "plan.gif"
    assert main(["animate", "puma560_report", str(csv), "--out", str(gif), "--every", "2"]) == 0
    assert "12 frames" in capsys.readouterr().out
    with Image.open(gif) as im:
        assert im.n_frames == 12
        first = np.asarray(im.convert("RGB"), dtype=float)
        im.seek(11)
        last = np.asarray(im.convert("RGB"), dtype=float)
    assert first.std() > 5 and np.abs(first - last).mean() > 0.1  # the arm moved
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q1,q2\n0,1,2\n")
    assert main(["animate", "puma560_report", str(bad), "--out", str(gif)]) == 2
    assert "no column q3" in capsys.readouterr().err


def test_viewer_sliders_move_the_arm(puma):
    fig, sliders = draw.view(puma, show=False)
    assert [s.label.get_text() for s in sliders] == [f"q{i} [deg]" for i in range(1, 7)]
    q = np.radians([0, -30, 45, 0, 20, 0])
    for s, v in zip(sliders, np.degrees(q)):
        s.set_val(v)
    tool = _xyz(_lines(fig, "tool")[0])
    assert np.abs(tool[-1] - rk.fk(numeric_chain(puma.robot), q)[:3, 3]).max() < 1e-9


def test_draw_cli_degrees_radians_and_errors(tmp_path, capsys):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["draw", "puma560", "--q", "0", "-90", "90", "0", "0", "0", "--out", str(a)]) == 0
    assert main(["draw", "puma560", "--q", "0", str(-np.pi / 2), str(np.pi / 2), "0", "0", "0", "--radians",
                 "--out", str(b)]) == 0
    assert np.abs(matplotlib.image.imread(a) - matplotlib.image.imread(b)).max() < 0.05
    capsys.readouterr()
    assert main(["draw", "puma560", "--q", "1", "2", "--out", str(a)]) == 2
    assert "expected 6" in capsys.readouterr().err
    assert main(["view", "puma560"]) == 2 or __import__("os").environ.get("DISPLAY")
