"""``kinegen export --format urdf`` (:func:`kinegen.model.export.to_urdf`) with hostile free text and
names (security issue #14): the output is one well-formed XML document with exactly one comment,
no document type or entity, the numbers of :func:`joint_frames` exactly, and it imports back to
the same robot."""
import dataclasses
import xml.etree.ElementTree as ET
from xml.parsers import expat

import numpy as np
import pytest

import kinegen
from kinegen.model.export import MAX_DESCRIPTION, NOT_XML, comment_text, joint_frames, to_urdf
from kinegen.model.urdf import load_urdf

ROBOT = "puma560"  # has points of interest; its published inertias are not rigid bodies' (inertia_check="psd")
HOSTILE = [
    "-->", "--->", "x -->", "-", "ends with -", "--", "---", "- - -",
    '<!DOCTYPE x [<!ENTITY a "b">]>', '--><!DOCTYPE x [<!ENTITY a "b">]><robot name="evil"/><!--',
    "]]>", "<![CDATA[x]]>", "&amp; &lt; <robot/> \"quotes\" 'apos'",
    "nul\x00here", "vt\x0bff\x0c esc\x1b", "line\u2028sep\u2029next", "lone\ud800surrogate\udfff", "\ufffe\uffff",
    "x" * 100_000, "-" * 1001, "crlf\r\ntab\t",
]


def xml_events(text: str) -> dict:
    """What expat sees in ``text`` as UTF-8: comments, document types and entity declarations."""
    seen: dict = {"comments": [], "doctypes": 0, "entities": 0}
    parser = expat.ParserCreate()
    parser.CommentHandler = seen["comments"].append

    def count(key):
        return lambda *_: seen.__setitem__(key, seen[key] + 1)

    parser.StartDoctypeDeclHandler = count("doctypes")
    parser.EntityDeclHandler = count("entities")
    parser.Parse(text.encode("utf-8"), True)  # raises on a lone surrogate or a malformed document
    return seen


def tree_with_comments(text: str) -> ET.Element:
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
    parser.feed(text)
    return parser.close()


@pytest.fixture(scope="module")
def plain():
    robot = kinegen.robot(ROBOT)
    return robot, load_urdf(to_urdf(robot), tip="tool", inertia_check="psd")


@pytest.mark.parametrize("description", HOSTILE, ids=lambda d: repr(d[:24]))
def test_a_hostile_description_stays_inside_one_comment(description, plain):
    robot, imported = plain
    text = to_urdf(dataclasses.replace(robot, description=description))
    seen = xml_events(text)
    assert seen["doctypes"] == seen["entities"] == 0 and len(seen["comments"]) == 1
    (comment,) = seen["comments"]
    assert "--" not in comment and not comment.endswith("-") and NOT_XML.search(comment) is None
    root = tree_with_comments(text)
    comments = [c for c in root if c.tag is ET.Comment]
    assert len(comments) == 1 and comments[0].text == comment and root[0] is comments[0]
    assert [c.tag for c in root if c.tag is not ET.Comment] == [c.tag for c in ET.fromstring(to_urdf(robot))]
    back = load_urdf(text, tip="tool", inertia_check="psd")
    assert back == imported and back.description == imported.description


def test_comment_text_removes_what_could_end_the_comment():
    assert comment_text("a-->b") == "a>b"
    assert comment_text("a--->b") == "a->b"
    assert comment_text("------") == "" and comment_text("-----") == ""
    assert comment_text("x-") == "x" and comment_text("x - -") == "x - "
    assert comment_text("a\x00b\x0bc\x1bd\ufffee\ud800f\uffff") == "abcdef"
    assert comment_text("keeps\ttab\nnewline\rcr\u2028ls \u00e9\U0001F916") == \
        "keeps\ttab\nnewline\rcr\u2028ls \u00e9\U0001F916"


def test_a_long_description_is_clipped_so_the_export_reimports(plain):
    robot, _ = plain
    text = to_urdf(dataclasses.replace(robot, description="y" * 100_000))
    (comment,) = xml_events(text)["comments"]
    assert "y" * MAX_DESCRIPTION in comment and "y" * (MAX_DESCRIPTION + 1) not in comment
    assert "(100000 characters)" in comment and len(text) < 10_000


def test_hostile_names_are_escaped_attribute_values():
    robot = kinegen.robot("handbook6r")
    name = 'r"><!DOCTYPE x [<!ENTITY a "b">]><x a="&amp;\x00'
    joints = (dataclasses.replace(robot.joints[0], name='j1"/><evil attr="1\x0b'),) + robot.joints[1:]
    text = to_urdf(dataclasses.replace(robot, name=name, joints=joints))
    seen = xml_events(text)
    assert seen["doctypes"] == seen["entities"] == 0 and len(seen["comments"]) == 1
    root = ET.fromstring(text)
    assert root.get("name") == name.replace("\x00", "")
    assert root.find("joint").get("name") == 'j1"/><evil attr="1'
    assert root.find("evil") is None and root.find("x") is None
    back = load_urdf(text, tip="tool")
    assert back.joints[0].name == 'j1"/><evil attr="1' and back.dof == robot.dof


@pytest.mark.parametrize("name", ["puma560", "ur5", "panda"])
def test_the_numbers_are_those_of_joint_frames_exactly(name):
    robot = kinegen.robot(name)
    text = to_urdf(robot)
    assert text == to_urdf(kinegen.robot(name))  # deterministic
    jf = joint_frames(robot)
    written = lambda x: 0.0 if abs(x) < 1e-15 else float(x)
    root = ET.fromstring(text)
    links = {el.get("name"): el for el in root.findall("link")}
    joints = {el.find("child").get("link"): el for el in root.findall("joint")}
    for k in range(1, robot.dof + 1):
        inertial = links[f"link{k}"].find("inertial")
        assert float(inertial.find("mass").get("value")) == written(jf.masses[k - 1])
        got = [float(inertial.find("inertia").get(key)) for key in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")]
        I = jf.inertias[k - 1]
        assert got == [written(I[a, b]) for a, b in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2))]
        assert [float(v) for v in inertial.find("origin").get("xyz").split()] == [written(v) for v in jf.coms[k - 1]]
        xyz = [float(v) for v in joints[f"link{k}"].find("origin").get("xyz").split()]
        assert xyz == [written(v) for v in jf.placements[k - 1][:3, 3]]
    tool_xyz = [float(v) for v in joints["tool"].find("origin").get("xyz").split()]
    assert tool_xyz == [written(v) for v in jf.tool[:3, 3]]
    assert np.isfinite(jf.masses).all()


def test_cli_export_prints_the_same_document(capsys):
    from kinegen.cli import main
    assert main(["export", "handbook6r"]) == 0
    assert capsys.readouterr().out == to_urdf(kinegen.robot("handbook6r"))
