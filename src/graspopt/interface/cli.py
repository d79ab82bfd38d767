"""The ``graspopt`` command line: subcommands over the library.

Millimetres and degrees on the command line and in tables; SI units (m, rad) in ``--json``.
Errors print one line ``graspopt: error: ...`` and exit with status 1 (usage errors: 2).
"""

from __future__ import annotations

import argparse
import math
import sys
from collections.abc import Sequence

import numpy as np

from .. import __version__
from ..errors import GraspoptError, InvalidInput
from ..units import deg, mm
from .options import (
    MAX_TRANSLATION_MM,
    Parser,
    add_start_args,
    angle_deg,
    length_mm,
    material_arg,
    material_label,
    positive_mm,
    rotation_deg,
    start_q,
)
from .outputs import FIGURE_FORMATS, output_dir, output_file, print_json, save_figure
from .progress import progress_bar

__all__ = ["main"]


def _hand_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--hand", default="prototype", help="prototype | allegro-right | allegro-left | PATH.urdf (default: prototype)"
    )
    p.add_argument(
        "--lock",
        action="append",
        metavar="NAME[=DEG]",
        help="fix a joint of the hand (e.g. a wrist) at DEG [deg] (default 0); repeatable",
    )
    p.add_argument(
        "--tip",
        action="append",
        metavar="FINGER=FRAME[@X,Y,Z]",
        help="name a fingertip: its frame, or a link plus an offset [mm] in its frame; repeatable",
    )


def _parse_lock(items: Sequence[str] | None) -> dict[str, float] | None:
    """``--lock NAME[=DEG]`` -> joint name -> value [rad]."""
    if not items:
        return None
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        try:
            float(value) if sep else 0.0
        except ValueError:
            raise InvalidInput(f"--lock {item}: expected NAME or NAME=DEG, e.g. --lock wrist=0") from None
        out[name.strip()] = float(angle_deg(f"--lock {name.strip()}", [value])[0]) if sep else 0.0
    return out


def _parse_tips(items: Sequence[str] | None) -> dict[str, object] | None:
    """``--tip FINGER=FRAME[@X,Y,Z]`` ([mm]) -> finger -> frame or (link, offset [m])."""
    if not items:
        return None
    out: dict[str, object] = {}
    for item in items:
        finger, sep, frame = item.partition("=")
        link, at, offset = frame.partition("@")
        try:
            xyz = tuple(float(length_mm(f"--tip {finger}", [v])[0]) for v in offset.split(",")) if at else ()
        except ValueError:  # InvalidInput too: not a number, not finite, or over 10 m
            xyz = ()
        if not (sep and finger and link) or (at and len(xyz) != 3):
            raise InvalidInput(
                f"--tip {item}: expected FINGER=FRAME or FINGER=LINK@X,Y,Z [mm], e.g. --tip A=A_link4@0,0,30"
            )
        out[finger] = (link, xyz) if at else link
    return out


def _load(args: argparse.Namespace):  # noqa: ANN202
    """The hand of ``--hand``, ``--lock`` and ``--tip``."""
    from ..model.hand import load_hand

    return load_hand(args.hand, lock=_parse_lock(args.lock), tips=_parse_tips(args.tip))  # type: ignore[arg-type]


def _json_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--json", action="store_true", help="print one JSON object (SI units) instead of tables")


def _solver_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--solver",
        default="auto",
        choices=("auto", "closed-form", "casadi"),
        help="auto: the closed form where the finger allows it, else CasADi (default auto)",
    )


def _fingers_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--fingers", nargs="+", default=None, metavar="NAME", help="grasping fingers (default: all)")


def _cones_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument("--cones", action="store_true", help="also draw the friction cones, the holding line and the margin")


# ---------------------------------------------------------------------------------- commands
def _cmd_hand(args: argparse.Namespace) -> int:
    from ..model.generator import PROTOTYPE, write_hand_urdf

    if args.generate:
        out = output_file("--generate", args.generate, suffixes=("urdf", "xml"))
        changes = {
            k: positive_mm(f"--{k.replace('_', '-')}", v)
            for k, v in (
                ("base_radius", args.base_radius),
                ("l1", args.l1),
                ("l2", args.l2),
                ("l3", args.l3),
                ("l4", args.l4),
                ("fingertip_radius", args.fingertip_radius),
            )
            if v is not None
        }
        params = PROTOTYPE.with_(n_fingers=args.n_fingers, name=args.name, **changes)
        path = write_hand_urdf(out, params)
        print(f"wrote {path.resolve()} ({params.n_fingers} fingers)")
        return 0
    hand = _load(args)
    q = hand.neutral() if args.q is None else hand.check_q(angle_deg("--q", args.q))
    points = hand.contact_points(q)
    rows = []
    for f in hand.fingers:
        structure = "closed form"
        if not hand.is_paper_structured(f):
            try:
                hand.paper_finger(f)
            except GraspoptError as exc:
                structure = f"NLP ({str(exc).removeprefix(f'finger {f.name!r}: ')})"
        rows.append(
            {
                "name": f.name,
                "joints": list(f.joint_names),
                "mimic_joints": list(f.mimic_joint_names),
                "contact_frame": f.contact_frame,
                "tip_radius": f.tip_radius,
                "tip_radius_source": f.tip_radius_source,
                "closed_form": hand.is_paper_structured(f),
                "structure": structure,
                "contact_point": [float(v) for v in points[f.name]],
            }
        )
    if args.json:
        print_json(
            {
                "urdf": str(hand.urdf) if hand.urdf else None,
                "nq": hand.nq,
                "joint_names": list(hand.joint_names),
                "locked": hand.locked,
                "q": [float(v) for v in q],
                "fingers": rows,
            }
        )
        return 0
    from ..units import table

    locked = ", ".join(f"{k}={deg(v):g} deg" for k, v in hand.locked.items())
    print(f"{hand.urdf}  ({hand.nq} joints{'; locked ' + locked if locked else ''})")
    print(f"q [deg] = {' '.join(f'{deg(v):.2f}' for v in q)}{' (mid-range)' if args.q is None else ''}")
    print(
        table(
            ["finger", "joints", "contact frame", "tip r [mm]", "contact point [mm]", "structure"],
            [
                [
                    r["name"],
                    " ".join(r["joints"]) + "".join(f" ({m} mimic)" for m in r["mimic_joints"]),
                    r["contact_frame"],
                    mm(r["tip_radius"]),
                    " ".join(f"{mm(v):.2f}" for v in r["contact_point"]),
                    r["structure"],
                ]
                for r in rows
            ],
        )
    )
    return 0


def _cmd_materials(args: argparse.Namespace) -> int:
    from ..contact.materials import clearance_radius, materials

    rows = []
    for m in materials():
        rows.append(
            {
                "name": m.name,
                "display_name": m.display_name,
                "hardness": m.hardness,
                "youngs_modulus": m.youngs_modulus,
                "friction_coefficient": m.friction_coefficient,
                "friction_angle": m.friction_angle,
                "clearance_radius": clearance_radius(m),
                "sources": dict(m.sources),
            }
        )
    if args.json:
        print_json({"materials": rows})
        return 0
    from ..units import table

    print(
        table(
            ["material", "hardness", "E [MPa]", "mu", "lambda [deg]", "r [mm]"],
            [
                [
                    r["name"],
                    r["hardness"],
                    (r["youngs_modulus"] or math.nan) / 1e6,
                    r["friction_coefficient"],
                    deg(r["friction_angle"]),
                    mm(r["clearance_radius"]),
                ]
                for r in rows
            ],
        )
    )
    print("\nSources:")
    for r in rows:
        for key, src in r["sources"].items():
            print(f"  {r['name']}.{key}: {src}")
    return 0


def _displacement(args: argparse.Namespace):  # noqa: ANN202
    from ..model.objects import Displacement

    t = length_mm("--translate", args.translate, MAX_TRANSLATION_MM)
    return Displacement(translation=t, rotation_vector=rotation_deg(args.rotate))


def _grasp(args: argparse.Namespace, hand, obj):  # noqa: ANN001, ANN202
    """The paper's start, or the user's configuration (``--q`` [deg], ``--com`` [mm])."""
    from ..planning.start import initial_grasp

    q, com = start_q(args)
    if q is None:  # the paper's start, or a synthesised grasp on any other hand
        return initial_grasp(hand, obj, fingers=args.fingers, material=args.material)
    return initial_grasp(hand, obj.moved_to(com), q=q, fingers=args.fingers)


def _cmd_grasp(args: argparse.Namespace) -> int:
    """Synthesise a grasp: q (with joint names), COM, contacts, margin and θ1 domains."""
    from ..model.objects import parse_object
    from ..planning.synthesis import synthesize_grasp
    from ..units import table
    from .domains import domain_lines, grasp_domains

    hand = _load(args)
    g = synthesize_grasp(hand, parse_object(args.object), args.material, fingers=args.fingers, seed=args.seed)
    rep = g.synthesis
    # the continuation costs ~0.15-0.4 s per finger beside the synthesis' seconds (Allegro, 2 cores);
    # g.hand: a cube grasp on tip spheres has its contacts placed (graspopt.model.placed)
    domains = grasp_domains(g.hand, g, args.material)
    if args.json:
        out = {
            "urdf": str(hand.urdf) if hand.urdf else None,
            "joint_names": list(hand.joint_names),
            "q": g.q.tolist(),
            "fingers": list(g.fingers),
            "object": {"label": g.obj.label, "com": g.com.tolist()},
            "contacts": {f: g.contacts[f].tolist() for f in g.fingers},
            "material": material_label(args.material),
            "margin": rep.margin,
            "measure": rep.measure,
            "why": rep.why,
            "seconds": rep.seconds,
            "theta1_domain": {  # the paper's formula, closed-form fingers; "applicable": its premises hold
                f: {k: d["analytic"][k] for k in ("sub", "main", "applicable")}
                for f, d in domains.items()
                if d["analytic"] is not None
            },
            "theta1_domains": domains,
        }
        print_json(out)
        return 0
    label = material_label(args.material)
    print(f"{hand.urdf.name if hand.urdf else 'hand'}: {g.obj.label}, {label}: {rep.why} ({rep.seconds:.2f} s)")
    print(f"com [mm]: {', '.join(f'{mm(v):.4f}' for v in g.com)}   margin: {deg(rep.margin):.2f} deg")
    print(table(["joint", "q [deg]"], [[n, f"{deg(v):.6f}"] for n, v in zip(hand.joint_names, g.q, strict=True)]))
    print(table(["finger", "contact [mm]"], [[f, ", ".join(f"{mm(v):.4f}" for v in g.contacts[f])] for f in g.fingers]))
    print("theta1 domains (how far each finger's first joint may turn from this grasp):")
    for line in domain_lines(domains, label):
        print(line)
    return 0


def _cmd_plan(args: argparse.Namespace) -> int:
    from ..model.objects import parse_object
    from ..planning.planner import plan
    from ..units import table
    from .report import plan_json

    figure = output_file("--plot", args.plot, suffixes=FIGURE_FORMATS) if args.plot else None
    motion = _displacement(args)
    hand = _load(args)
    grasp = _grasp(args, hand, parse_object(args.object))
    obj = grasp.obj
    load = "gravity" if args.gravity else None
    p = plan(hand, grasp, motion, args.material, solver=args.solver, steps=args.steps, wrench=load)
    if figure is not None:
        from .plots import plot_plan

        save_figure(plot_plan(p, cones=args.cones).figure, figure)
    if args.json:
        print_json(plan_json(p))
    else:
        print(
            f"{hand.urdf.name if hand.urdf else 'hand'}: {obj.label}, {p.contact.material.name}, solver {p.solver}, "
            f"{len(p.steps)}/{p.n_steps} steps, {p.status} ({1e3 * p.seconds:.1f} ms)"
        )
        rows = []
        shown = list(p.steps[:: max(1, len(p.steps) // 10)])
        if p.steps and shown[-1] is not p.steps[-1]:
            shown.append(p.steps[-1])
        for s in shown:
            rows.append(
                [
                    s.index,
                    *[f"{deg(v):.3f}" for v in s.q],
                    f"{mm(s.max_contact_error):.2e}",
                    "yes" if s.equilibrium.holds else "NO",
                    f"{deg(float(s.equilibrium.margin)):.2f}",
                ]
            )
        print(
            table(
                ["step", *(f"{n} [deg]" for n in hand.joint_names), "contact err [mm]", "holds", "margin [deg]"], rows
            )
        )
        if figure is not None:
            print(f"figure: {figure}")
    if not p.ok:
        # Adaptive steps may halve: the step index can pass the nominal count, so say how far it got.
        where = (
            ""
            if p.status == "equilibrium-lost"
            else f"stopped at {100 * p.fraction_reached:.1f} % of the motion (step {p.failed_step}, "
            f"{p.n_steps} nominal steps) and failed ({p.stopped_because}): "
        )
        print(f"graspopt: error: {where}{p.reason}", file=sys.stderr)
        return 1
    return 0


def _cmd_equilibrium(args: argparse.Namespace) -> int:
    from ..contact.equilibrium import equilibrium
    from ..model.objects import parse_object
    from ..planning.start import initial_grasp

    q, _ = start_q(args, com_needed=False)
    hand = _load(args)
    obj = None
    if q is None:
        grasp = initial_grasp(hand, parse_object(args.object), fingers=args.fingers)
        q, obj = grasp.q, grasp.obj
    load = "gravity" if args.gravity else None
    e = equilibrium(hand, q, args.material, fingers=args.fingers, wrench=load, obj=obj, mass=args.mass)
    data = e.as_json()
    if args.json:
        print_json({"q": [float(v) for v in q], **data})
        return 0
    if e.wrench is None:
        detail = f"{int(e.pair.holding.sum())} of 16 lines hold (pair {e.fingers[0]}-{e.fingers[1]})"
    else:
        forces = ", ".join(f"{f} {np.round(v, 3).tolist()}" for f, v in zip(e.fingers, e.wrench.forces, strict=True))
        detail = f"{'with gravity, ' if load else ''}forces [N]: {forces}"
    print(f"grasp {'holds' if e.holds else 'FAILS'}: margin {deg(float(e.margin)):.3f} deg, {detail}")
    return 0


def _cmd_domain(args: argparse.Namespace) -> int:
    """The θ1 domains at the paper's start, the user's ``--q`` or a synthesised grasp (any hand)."""
    from ..model.grasp import grasping_finger
    from ..model.objects import parse_object
    from .domains import domain_lines, grasp_domains

    start_q(args)  # --q / --com checked before the hand is loaded
    hand = _load(args)
    grasp = _grasp(args, hand, parse_object(args.object))
    hand = grasp.hand  # a cube grasp on tip spheres has its contacts placed (graspopt.model.placed)
    fingers = grasp.fingers if args.finger is None else (grasping_finger(hand, grasp, args.finger),)
    cont = args.method in ("continuation", "both")
    bar = progress_bar(4 * len(fingers) * cont, "continuation", enabled=cont and not args.json)
    domains = grasp_domains(hand, grasp, args.material, fingers, continuation=cont, progress=bar)
    label = material_label(args.material)
    if args.json:
        # the top-level keys: the first closed-form finger (the paper's finger A on the prototype)
        name = next((f for f in fingers if domains[f]["analytic"] is not None), fingers[0])
        a, c = domains[name]["analytic"], domains[name]["continuation"]
        print_json(
            {
                "finger": name,
                "material": label,
                "fingers": list(grasp.fingers),
                "q": grasp.q.tolist(),
                "com": grasp.com.tolist(),
                "analytic": None if a is None else {"sub": a["sub"], "main": a["main"]},
                "continuation": None if c is None else c["main"],
                "continuation_sub": None if c is None else c["sub"],
                "domains": domains,
            }
        )
        return 0
    for line in domain_lines(domains, label):
        print(line)
    return 0


def _cmd_tasks(args: argparse.Namespace) -> int:
    from ..planning.tasks import PAPER_OBJECTS, run_task
    from .report import task_rows, task_table

    folder = output_dir("--plot-dir", args.plot_dir) if args.plot_dir else None
    start_q(args)  # --q / --com checked before the hand is loaded
    hand = _load(args)
    grasps = {o: _grasp(args, hand, PAPER_OBJECTS[o]) for o in args.object}
    combos = [(t, o, m) for t in args.task for o in args.object for m in args.material]
    # one tick per plan, and one per figure: the bar covers the plotting stage too
    tick = progress_bar(len(combos) * (2 if folder else 1), "tasks", enabled=not args.json)
    results = []
    for t, o, m in combos:
        results.append(run_task(hand, t, o, m, solver=args.solver, steps=args.steps, grasp=grasps[o]))
        tick()
    rows = task_rows(results)
    if folder is not None:
        from .plots import plot_task, task_figure_name

        for r in results:
            save_figure(plot_task(r, cones=args.cones).figure, folder / task_figure_name(r))
            tick()
    if args.json:
        print_json({"tasks": rows})
    else:
        print(task_table(rows))
        if folder is not None:
            print(f"\nfigures in {folder}")
    failed = [r for r in rows if r["status"] != "ok"]
    for r in failed:
        print(
            f"graspopt: error: task {r['task']} ({r['object']}, {r['material']}) failed: {r['reason']}", file=sys.stderr
        )
    return 1 if failed else 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from ..sim import simulate_tasks
    from ..sim.run import simulate_motion, text_table

    hand = _load(args)
    if args.translate is not None or args.rotate:
        # Any displacement, as `plan` takes it: planned from the paper's start, then simulated.
        motion = _displacement(argparse.Namespace(translate=args.translate or (0.0, 0.0, 0.0), rotate=args.rotate))
        rows = [
            simulate_motion(motion, o, m, hand=hand, solver=args.solver, steps=args.steps).to_json()
            for o in args.object
            for m in args.material
        ]
    else:
        tasks = ("a", "b", "c", "d") if "all" in args.task else tuple(args.task)
        rows = simulate_tasks(tasks, tuple(args.object), tuple(args.material), hand=hand)
    if args.json:
        print_json({"tasks": rows})
    else:
        print(text_table(rows))
    bad = [r for r in rows if r["dropped"] or r["plan_status"] != "ok"]
    for r in bad:
        what = f"task {r['task']}" if r["task"] else "the motion"
        why = "the object dropped" if r["dropped"] else f"the plan is {r['plan_status']} (its solved steps were run)"
        print(f"graspopt: error: {what} ({r['object']}, {r['material']}): {why}", file=sys.stderr)
    return 1 if bad else 0


# ---------------------------------------------------------------------------------- parser
def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``graspopt``."""
    from ..contact.materials import materials

    names = [m.name for m in materials()]
    parser = Parser(prog="graspopt", description="In-hand manipulation planning with soft fingertips.")
    parser.add_argument("--version", action="version", version=f"graspopt {__version__}")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    p = sub.add_parser("hand", help="list the fingers of a hand, or generate a hand URDF from parameters")
    _hand_arg(p)
    _json_arg(p)
    p.add_argument(
        "--q",
        nargs="+",
        type=float,
        metavar="DEG",
        help="configuration for the contact points [deg] (default: mid-range)",
    )
    p.add_argument("--generate", metavar="FILE.urdf", help="write a generated hand's URDF instead")
    p.add_argument("--n-fingers", type=int, default=2, help="number of fingers of the generated hand (default 2)")
    p.add_argument("--name", default="generated_hand", help="robot name of the generated hand")
    for key in ("base_radius", "l1", "l2", "l3", "l4", "fingertip_radius"):
        p.add_argument(
            f"--{key.replace('_', '-')}", type=float, metavar="MM", help=f"{key} [mm] (default: the prototype's)"
        )
    p.set_defaults(func=_cmd_hand)

    p = sub.add_parser("materials", help="the fingertip materials and their sources")
    _json_arg(p)
    p.set_defaults(func=_cmd_materials)

    material_help = f"one of {', '.join(names)}, or a custom material E=MPA,mu=MU[,nu=NU] or r=MM,mu=MU"

    def grasp_args(p: argparse.ArgumentParser) -> None:
        _hand_arg(p)
        p.add_argument("--material", default="ecoflex-00-30", help=f"{material_help} (default ecoflex-00-30)")
        p.add_argument("--object", default="sphere:70", help="sphere:MM | cube:MM (default sphere:70)")
        _json_arg(p)

    p = sub.add_parser("grasp", help="synthesise a grasp of an object by two to four fingers (any hand)")
    grasp_args(p)
    p.add_argument(
        "--fingers", nargs="+", default=None, metavar="NAME", help="two to four fingers (default: best pair or set)"
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the starts (default 0)")
    p.set_defaults(func=_cmd_grasp)

    p = sub.add_parser("plan", help="plan a displacement of the grasped object")
    grasp_args(p)
    p.add_argument("--translate", nargs=3, default=(0, 0, 0), metavar=("X", "Y", "Z"), help="translation [mm]")
    p.add_argument(
        "--rotate", nargs=2, action="append", metavar=("AXIS", "DEG"), help="rotation about x|y|z [deg] (repeatable)"
    )
    _solver_arg(p)
    p.add_argument("--steps", type=int, default=None, help="number of steps (default: 1 mm / 1 deg per step)")
    p.add_argument(
        "--plot", metavar="FILE.png", help=f"draw the plan like the paper's Fig. 10 ({', '.join(FIGURE_FORMATS)})"
    )
    _cones_arg(p)
    add_start_args(p)
    _fingers_arg(p)
    p.add_argument("--gravity", action="store_true", help="check every step against the object's weight")
    p.set_defaults(func=_cmd_plan)

    p = sub.add_parser("equilibrium", help="the grasp equilibrium at a configuration (default: the paper's start)")
    grasp_args(p)
    add_start_args(p, com=False)
    _fingers_arg(p)
    p.add_argument("--gravity", action="store_true", help="hold the object's weight (gravity along -z)")
    p.add_argument("--mass", type=float, default=None, help="object mass with --gravity [kg] (default: solid PLA)")
    p.set_defaults(func=_cmd_equilibrium)

    p = sub.add_parser(
        "domain",
        help="the θ1 domains of a grasp, any hand (analytic and continuation; default: the start or synthesis)",
    )
    grasp_args(p)
    p.add_argument("--finger", default=None, help="finger whose θ1 turns (default: every grasping finger)")
    p.add_argument(
        "--method",
        default="both",
        choices=("analytic", "continuation", "both"),
        help="the paper's formula, continuation, or both (default both)",
    )
    add_start_args(p)
    _fingers_arg(p)
    p.set_defaults(func=_cmd_domain)

    p = sub.add_parser("tasks", help="the paper's four manipulation tasks (Fig. 10, Table III)")
    _hand_arg(p)
    _json_arg(p)
    p.add_argument(
        "--task", nargs="+", default=["a", "b", "c", "d"], choices=("a", "b", "c", "d"), help="tasks (default: all)"
    )
    p.add_argument(
        "--object", nargs="+", default=["sphere", "cube"], choices=("sphere", "cube"), help="objects (default: both)"
    )
    p.add_argument("--material", nargs="+", default=names, help=f"{material_help} (default: the built-in ones)")
    _solver_arg(p)
    p.add_argument("--steps", type=int, default=None, help="steps per task (default: 1 mm / 1 deg per step)")
    p.add_argument("--plot-dir", metavar="DIR", default=None, help="write a Fig. 10-like figure per task into DIR")
    _cones_arg(p)
    add_start_args(p)
    _fingers_arg(p)
    p.set_defaults(func=_cmd_tasks)

    p = sub.add_parser(
        "simulate", help="execute the paper's tasks, or any displacement, in MuJoCo (needs the 'sim' extra)"
    )
    _hand_arg(p)
    _json_arg(p)
    p.add_argument(
        "--translate", nargs=3, type=float, default=None, metavar=("X", "Y", "Z"), help="translation [mm] (not --task)"
    )
    p.add_argument(
        "--rotate", nargs=2, action="append", metavar=("AXIS", "DEG"), help="rotation about x|y|z [deg] (repeatable)"
    )
    _solver_arg(p)
    p.add_argument("--steps", type=int, default=None, help="plan steps (default: 1 mm / 1 deg per step)")
    p.add_argument(
        "--task", nargs="+", default=["all"], choices=("a", "b", "c", "d", "all"), help="tasks (default: all)"
    )
    p.add_argument("--object", nargs="+", default=["sphere"], help="sphere | cube | sphere:MM | cube:MM")
    p.add_argument("--material", nargs="+", default=["ecoflex-00-30"], help=f"{material_help} (default ecoflex-00-30)")
    p.set_defaults(func=_cmd_simulate)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit status (the console script exits with it)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if isinstance(getattr(args, "material", None), str | list):  # names stay names; KEY=VALUE,... a Material
            args.material = material_arg(args.material)
        return int(args.func(args))
    except GraspoptError as exc:
        print(f"graspopt: error: {exc}", file=sys.stderr)
        return 1


def run() -> None:
    """Entry point of the ``graspopt`` console script."""
    sys.exit(main())
