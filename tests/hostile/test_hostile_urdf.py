"""Hostile URDF sources and hand pairings: every one a documented error or a correct hand.

``load_hand`` takes a built-in name, a path, URDF text or HandParameters. Wrong types, byte
strings, byte-order marks, file names no file system takes, seeded truncations of a good URDF
and the classic malformed files each get their documented error. A grasp is planned only on
the hand that reproduces it.
"""

from __future__ import annotations

import random
from dataclasses import replace
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pytest
from corpus import proto, refused, start, within

import graspopt as go
from graspopt.errors import FrameNotFound, HandModelError, InvalidInput

SEED = 14
TEXT = Path(proto().urdf).read_text(encoding="utf-8")


# ----------------------------------------------------------------------------- sources
@pytest.mark.parametrize(
    "source",
    [
        TEXT.encode(),
        bytearray(TEXT.encode()),
        b"prototype",
        None,
        3,
        2.5,
        ["prototype"],
        {"urdf": TEXT},
        "\ufffe<robot/>",
        "\xff\xfe<\x00r\x00o\x00",
        "x" * 5000,
        "a" * 4097,
        "proto\0type",
    ],
    ids=lambda v: type(v).__name__ + str(len(v) if hasattr(v, "__len__") else ""),
)
def test_a_source_of_the_wrong_type_or_shape_is_invalid_input(source: object) -> None:
    refused(lambda: go.load_hand(source), InvalidInput, "source")


@pytest.mark.parametrize("tips", [[None], "A_contact", 3, {"A": 3}, {1: "A_contact"}, [b"A_contact"], np.array(["A"])])
def test_tips_of_the_wrong_type_are_invalid_input(tips: object) -> None:
    refused(lambda: go.load_hand("prototype", tips=tips), InvalidInput, "tips")


def test_a_tip_that_is_not_a_frame_is_frame_not_found() -> None:
    refused(lambda: go.load_hand("prototype", tips=["A_contact", "nowhere"]), FrameNotFound, "nowhere")


def test_a_bom_before_urdf_text_is_skipped() -> None:
    hand = go.load_hand("\ufeff" + TEXT)
    assert [f.name for f in hand.fingers] == ["A", "B"] and hand.nq == proto().nq


@pytest.mark.parametrize("encoding", ["utf-8-sig", "utf-16", "utf-16-le", "utf-16-be"])
def test_a_file_with_a_byte_order_mark_loads(tmp_path: Path, encoding: str) -> None:
    path = tmp_path / "hand.urdf"
    data = TEXT.encode(encoding)
    if encoding == "utf-16-le":
        data = b"\xff\xfe" + data
    elif encoding == "utf-16-be":
        data = b"\xfe\xff" + data
    path.write_bytes(data)
    hand = go.load_hand(path)
    q = start().q
    np.testing.assert_array_equal(hand.contact_points(q)["A"], proto().contact_points(q)["A"])


@pytest.mark.parametrize("name", ["n" * 300, "d/" * 2000 + "x", "missing.urdf", "/proc/self/status/x"])
def test_a_path_that_is_no_file_is_hand_model_error(name: str) -> None:
    refused(lambda: go.load_hand(name), HandModelError, "no URDF file")


def test_a_directory_or_binary_file_is_hand_model_error(tmp_path: Path) -> None:
    refused(lambda: go.load_hand(tmp_path), HandModelError, "no URDF file")
    binary = tmp_path / "x.urdf"
    binary.write_bytes(bytes(range(256)))
    refused(lambda: go.load_hand(binary), HandModelError, "cannot read")


def _truncations() -> list[int]:
    rng = random.Random(SEED)
    end = TEXT.rindex("</robot>")
    return sorted(rng.sample(range(1, end), 40))


@pytest.mark.parametrize("cut", _truncations())
def test_a_truncated_urdf_is_hand_model_error(cut: int) -> None:
    """Any cut before ``</robot>`` leaves XML that is not well-formed."""
    refused(lambda: go.load_hand(TEXT[:cut]), HandModelError, "<URDF string>")


MALFORMED = {
    "not xml": ("<robot name='x'><link name='a'>", "not well-formed"),
    "wrong root": ("<hand name='x'/>", "expected a <robot> root"),
    "missing parent": (
        "<robot name='x'><link name='a'/><joint name='j' type='fixed'><parent link='z'/>"
        "<child link='a'/></joint></robot>",
        "parent link",
    ),
    "no limit": (
        "<robot name='x'><link name='a'/><link name='b'/><joint name='j' type='revolute'><parent link='a'/>"
        "<child link='b'/><axis xyz='0 0 1'/></joint></robot>",
        "has no <limit>",
    ),
    "two roots": ("<robot name='x'><link name='a'/><link name='b'/></robot>", "exactly one root link"),
    "no finger": ("<robot name='x'><link name='a'/></robot>", "no fingertip"),
}


@pytest.mark.parametrize("case", sorted(MALFORMED))
def test_a_malformed_urdf_is_hand_model_error_naming_what_is_wrong(case: str) -> None:
    text, words = MALFORMED[case]
    refused(lambda: go.load_hand(text), HandModelError, words)


# ----------------------------------------------------------------------------- pairings
def _other_hands() -> dict[str, go.Hand]:
    return {
        "longer l2": go.load_hand(go.PROTOTYPE.with_(l2=0.055)),
        "wider base": go.load_hand(go.PROTOTYPE.with_(base_radius=0.080)),
        "three fingers": go.load_hand(go.PROTOTYPE.with_(n_fingers=3)),
        "allegro": go.load_hand("allegro-right"),
    }


OTHERS = _other_hands()


@pytest.mark.parametrize("other", sorted(OTHERS))
def test_a_grasp_of_one_hand_is_refused_on_another(other: str) -> None:
    """Accepted before, the first step jumped 15 deg; now every entry that takes a grasp refuses it."""
    hand, g, d = OTHERS[other], start(), go.Displacement(translation=(0.0, 0.0, 0.002))
    refused(lambda: go.plan(hand, g, d, "ecoflex-00-30"), InvalidInput, "grasp", "not on")
    refused(lambda: go.analytic_domain(hand, g, "ecoflex-00-30", "A"), InvalidInput, "grasp")
    refused(lambda: go.continuation_domain(hand, g, "ecoflex-00-30", "A"), InvalidInput, "grasp")


def test_the_same_urdf_loaded_twice_accepts_the_grasp() -> None:
    again = go.load_hand("prototype")
    p = go.plan(again, start(), go.Displacement(translation=(0.0, 0.0, 0.002)), "ecoflex-00-30")
    assert p.ok and p.steps[-1].max_contact_error < 1e-12


@pytest.mark.parametrize("shift", [1e-8, 1e-5, 1e-3])
def test_a_grasp_whose_contacts_are_not_its_fk_is_refused(shift: float) -> None:
    g = start()
    moved = {f: c + np.array([shift, 0.0, 0.0]) for f, c in g.contacts.items()}
    forged = replace(g, hand=go.load_hand("prototype"), contacts=MappingProxyType(moved))
    refused(lambda: go.plan(proto(), forged, go.Displacement(), "ecoflex-00-30"), InvalidInput, "grasp", "mm from")


# ----------------------------------------------------------------------------- load's refusals
def _chain(n: int, axis: str = "0 1 0", kind: str = "revolute", extra: str = "") -> str:
    """A chain of ``n`` joints of ``kind`` about ``axis`` (a plain, otherwise valid URDF)."""
    links = "".join(f"<link name='l{i}'/>" for i in range(n + 1))
    limit = "<limit lower='-1' upper='1' effort='1' velocity='1'/>" if kind in ("revolute", "prismatic") else ""
    joints = "".join(
        f"<joint name='j{i}' type='{kind}'><parent link='l{i}'/><child link='l{i + 1}'/>"
        f"<origin xyz='0 0 0.01'/><axis xyz='{axis}'/>{limit}</joint>"
        for i in range(n)
    )
    return f"<robot name='chain'>{links}{joints}{extra}</robot>"


def _tree(n: int) -> str:
    """``n`` one-joint fingers on one palm: a wide tree of moving joints."""
    links = "<link name='palm'/>" + "".join(f"<link name='t{i}'/>" for i in range(n))
    joints = "".join(
        f"<joint name='j{i}' type='revolute'><parent link='palm'/><child link='t{i}'/>"
        "<axis xyz='0 1 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint>"
        for i in range(n)
    )
    return f"<robot name='tree'>{links}{joints}</robot>"


LOAD_REFUSALS = {
    "zero axis": (_chain(3, "0 0 0"), "axis"),
    "tiny axis": (_chain(3, "0 1e-300 0"), "axis"),
    "nan axis": (_chain(3, "0 nan 0"), "axis"),
    "inf axis": (_chain(3, "inf 0 0"), "axis"),
    "4000-link chain (segfaulted)": (_chain(3999, kind="fixed"), "links"),
    "1000-joint tree (23 GB of Data)": (_tree(1000), "MAX_LINKS"),
    "200-joint tree": (_tree(200), "moving joints"),
    "65 moving joints": (_chain(65), "moving joints"),
    "3 MiB": (_chain(3)[:-8] + "<!--" + "x" * (3 << 20) + "--></robot>", "bytes"),
    "entities": ("<!DOCTYPE r [<!ENTITY a 'b'>]>" + _chain(2), "ENTITY"),
    "duplicate link": (_chain(2).replace("<link name='l2'/>", "<link name='l1'/>"), "l1"),
    "duplicate joint": (_chain(2).replace("name='j1'", "name='j0'"), "j0"),
}


@pytest.mark.parametrize("case", sorted(LOAD_REFUSALS))
def test_a_hand_over_the_limits_or_with_a_broken_axis_is_refused_before_parsing(case: str) -> None:
    text, words = LOAD_REFUSALS[case]
    message = refused(lambda: within(10.0, lambda: go.load_hand(text)), HandModelError)
    assert words in message, message
