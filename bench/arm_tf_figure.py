"""docs/arm_tf.png: the deflected arm as RViz would draw it, from plant_sim's /tf and URDF.

Starts plant_sim (tudora3, freerun at real time, its own ROS_DOMAIN_ID) at a pose with every
passive joint pushed `--hit` rad beyond its gravity rest, so the arm rings; records /tf,
/tf_static, joint_states_full and robot_description over DDS; takes the /tf set with the
largest tip deflection and draws every URDF visual (boxes, cylinders, spheres) at its link's
pose composed from the received transforms — what a RobotModel display does. The undeformed
arm at the same joint angles (the URDF with the passive joints at 0, by pinocchio) is drawn
as a grey outline. Prints `key=value` figures last.

    .venv/bin/python bench/arm_tf_figure.py [--out docs/arm_tf.png] [--hit 0.03]
"""
from __future__ import annotations

import argparse
import os
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from flexarm_nodes.models.kinematics import rpy_matrix
from flexarm_nodes.sim.link_frames import FrameTree

ROBOT = 'tudora3'
Q0 = (0.5, -0.5, 1.1)
TIP = 'forearm_tip'


def urdf_visuals(urdf: str) -> dict[str, list[tuple[str, tuple[float, ...], np.ndarray,
                                                     np.ndarray]]]:
    """link → [(kind, size, R, p)] of its <visual> elements (R, p: the origin in the link)."""
    out: dict[str, list] = {}
    for link in ET.fromstring(urdf).iter('link'):
        for vis in link.findall('visual'):
            o = vis.find('origin')
            xyz = [float(v) for v in (o.get('xyz', '0 0 0') if o is not None
                                      else '0 0 0').split()]
            rpy = [float(v) for v in (o.get('rpy', '0 0 0') if o is not None
                                      else '0 0 0').split()]
            g = vis.find('geometry')[0]
            if g.tag == 'box':
                size = tuple(float(v) for v in g.get('size').split())
            elif g.tag == 'cylinder':
                size = (float(g.get('radius')), float(g.get('length')))
            else:
                size = (float(g.get('radius')),)
            out.setdefault(link.get('name'), []).append(
                (g.tag, size, rpy_matrix(rpy), np.array(xyz)))
    return out


def shape_faces(kind: str, size, R: np.ndarray, p: np.ndarray, n: int = 14
                ) -> list[np.ndarray]:
    """Polygons (k, 3) of a shape placed at (R, p)."""
    if kind == 'box':
        h = np.asarray(size) / 2.0
        c = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h
        idx = ((0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4),
               (1, 3, 7, 5))
        pts = c @ R.T + p
        return [pts[list(f)] for f in idx]
    a = np.linspace(0.0, 2 * np.pi, n + 1)
    if kind == 'cylinder':
        r, length = size
        ring = np.column_stack([r * np.cos(a), r * np.sin(a), np.zeros_like(a)])
        lo, hi = ring + [0, 0, -length / 2], ring + [0, 0, length / 2]
        faces = [np.array([lo[i], lo[i + 1], hi[i + 1], hi[i]]) for i in range(n)]
        faces += [lo, hi]
    else:
        r = size[0]
        b = np.linspace(-np.pi / 2, np.pi / 2, n // 2 + 1)
        pt = [[r * np.cos(bb) * np.cos(aa), r * np.cos(bb) * np.sin(aa), r * np.sin(bb)]
              for bb in b for aa in a]
        grid = np.array(pt).reshape(len(b), len(a), 3)
        faces = [np.array([grid[i, j], grid[i, j + 1], grid[i + 1, j + 1], grid[i + 1, j]])
                 for i in range(len(b) - 1) for j in range(n)]
    return [f @ R.T + p for f in faces]


def record(hit: float, timeout: float = 60.0) -> dict:
    """Run plant_sim and collect what a viewer receives."""
    import rclpy
    from rclpy.experimental import EventsExecutor

    from flexarm_msgs_py import convert as cv
    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import topic
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.runtime.domain import acquire_domain_id
    from flexarm_nodes.runtime.launcher import ProcessGroup, node_argv

    os.environ.setdefault('ROS_DOMAIN_ID', str(acquire_domain_id()))
    rest = build_plant(ROBOT).elastic_rest(Q0)
    got: dict[str, list] = {k: [] for k in ('tf', 'tf_static', 'joint_states_full',
                                             'robot_description')}
    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('arm_tf_figure', namespace='/flexarm', context=ctx)
    for key in (*got, 'joint_states', 'strain', 'tip_accel'):
        spec = topic(key)
        node.create_subscription(spec.msg_class(), spec.name,
                                 got[key].append if key in got else (lambda _m: None),
                                 topic_qos(key))
    ex = EventsExecutor(context=ctx)
    ex.add_node(node)
    group = ProcessGroup()
    try:
        child = group.start('plant_sim', node_argv('plant_sim', {
            'robot': ROBOT, 'clock_mode': 'freerun', 'max_rtf': 1.0, 'stop_after': 1.0,
            'wait_for_subscribers': 1, 'initial_q': list(Q0),
            'initial_elastic': [float(v) + hit for v in rest]}))
        deadline = time.monotonic() + timeout
        while child.proc.poll() is None and time.monotonic() < deadline:
            ex.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 0.3
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
    finally:
        group.stop()
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    if not (got['tf'] and got['tf_static'] and got['robot_description']):
        raise SystemExit('arm_tf_figure: no /tf, /tf_static or robot_description received')
    full = {cv.stamp_to_ns(m.header.stamp): m for m in got['joint_states_full']}
    static = [f for _, f in cv.read_tf_message(got['tf_static'][-1])]
    sets = []
    for msg in got['tf']:
        frames = cv.read_tf_message(msg)
        if frames and frames[0][0] in full:
            sets.append((frames[0][0], [f for _, f in frames], full[frames[0][0]]))
    return {'static': static, 'sets': sets, 'urdf': got['robot_description'][-1].data}


def undeformed_poses(urdf: str, joints) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Link poses of the URDF at the actuated angles of `joints`, passive joints at 0."""
    import pinocchio as pin

    from flexarm_nodes.models.registry import build_plant

    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    actuated = set(build_plant(ROBOT).joint_names)
    x = np.zeros(model.nq)
    for name, v in zip(joints.name, joints.position):
        if name in actuated:
            x[model.joints[model.getJointId(name)].idx_q] = v
    pin.framesForwardKinematics(model, data, x)
    return {f.name: (data.oMf[i].rotation, data.oMf[i].translation)
            for i, f in enumerate(model.frames) if f.type == pin.FrameType.BODY}


def draw(run: dict, out: Path) -> dict[str, float]:
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    visuals = urdf_visuals(run['urdf'])
    best = None
    for stamp, frames, joints in run['sets']:
        tree = FrameTree(run['static'] + frames)
        ghost = undeformed_poses(run['urdf'], joints)
        tip = tree.pose(TIP, 'world')[1]
        ghost_tip = ghost[TIP][1] if TIP in ghost else tip
        d = float(np.linalg.norm(tip - ghost_tip))
        if best is None or d > best[0]:
            best = (d, stamp, tree, ghost)
    d, stamp, tree, ghost = best
    fig = plt.figure(figsize=(14, 5.2))
    views = ((25, -60, 'perspective', None), (0, -90, 'side (x-z): plane 2, forearm', 'y'),
             (90, -90, 'top (x-y): plane 1, upper arm', 'z'))
    for k, (elev, azim, label, normal) in enumerate(views):
        ax = fig.add_subplot(1, 3, k + 1, projection='3d')
        pts = []
        for link, shapes in visuals.items():
            R, p = tree.pose(link, 'world')
            for kind, size, Ro, po in shapes:
                faces = shape_faces(kind, size, R @ Ro, R @ po + p)
                pts.extend(faces)
                ax.add_collection3d(Poly3DCollection(
                    faces, facecolor='#9fb3c8' if kind == 'box' else '#3b5b92',
                    edgecolor='#203040', linewidths=0.2, alpha=0.95))
            if link in ghost:
                Rg, pg = ghost[link]
                for kind, size, Ro, po in shapes:
                    if kind == 'box':
                        ax.add_collection3d(Poly3DCollection(
                            shape_faces(kind, size, Rg @ Ro, Rg @ po + pg), facecolor='none',
                            edgecolor='#999999', linewidths=0.4, linestyle='--'))
        for f in tree.by_child:
            R, p = tree.pose(f, 'world')
            for axis, color in zip(R.T, ('r', 'g', 'b')):
                seg = np.array([p, p + 0.04 * axis])
                ax.plot(*seg.T, color=color, linewidth=0.6)
        allp = np.vstack(pts)
        lo, hi = allp.min(axis=0), allp.max(axis=0)
        c, half = (lo + hi) / 2, (hi - lo).max() / 2 + 0.02
        ax.set(xlim=(c[0] - half, c[0] + half), ylim=(c[1] - half, c[1] + half),
               zlim=(c[2] - half, c[2] + half), xlabel='x [m]', ylabel='y [m]',
               zlabel='z [m]')
        ax.set_box_aspect((1, 1, 1))
        ax.view_init(elev=elev, azim=azim)
        if normal is not None:          # the axis along the line of sight
            getattr(ax, f'set_{normal}ticks')([])
            getattr(ax, f'set_{normal}label')('')
        ax.set_title(label, fontsize=9)
    fig.suptitle(f'{ROBOT} from plant_sim /tf + robot_description at t = {stamp * 1e-9:.3f} s '
                 f'(sim): tip {d * 1e3:.1f} mm from the undeformed arm (grey, dashed); '
                 f'true scale', fontsize=9)
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return {'t_s': stamp * 1e-9, 'tip_deflection_mm': d * 1e3, 'frames': len(tree.by_child),
            'tf_sets': len(run['sets'])}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--out', type=Path, default=Path('docs/arm_tf.png'))
    ap.add_argument('--hit', type=float, default=0.03,
                    help='rad added to every passive joint at start (default 0.03)')
    args = ap.parse_args(argv)
    figures = draw(record(args.hit), args.out)
    print(f'wrote {args.out}')
    print(' '.join(f'{k}={v:.4g}' if isinstance(v, float) else f'{k}={v}'
                   for k, v in figures.items()))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
