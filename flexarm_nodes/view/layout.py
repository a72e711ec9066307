"""The Foxglove layout shipped in config/foxglove/flexarm.json, built with foxglove-sdk's
``foxglove.layouts`` (docs/foxglove.md):

- left, a 3D panel in frame ``world``: the arm's markers (``arm_markers``, the deflected
  links) and the URDF from ``robot_description`` posed by /tf (the plant's transforms,
  where they are published);
- right, top to bottom: joint positions [rad] and velocities [rad/s] from ``joint_states``,
  strain [µε] from ``strain``, and the nodes' health from ``status`` (diagnostics).

Topics are the wire contract's (flexarm_msgs_py.topics) in one namespace.
"""
from __future__ import annotations

import json

from flexarm_msgs_py.topics import DEFAULT_NAMESPACE, topic

WORLD_FRAME = 'world'


def _name(key: str, namespace: str) -> str:
    name = topic(key).name
    return name if name.startswith('/') else f'{namespace.rstrip("/")}/{name}'


def layout_json(namespace: str = DEFAULT_NAMESPACE, joints: int = 3) -> str:
    """The layout as the Foxglove app imports it (JSON text, keys sorted, indented)."""
    import foxglove.layouts as fl

    js, strain = _name('joint_states', namespace), _name('strain', namespace)

    def series(path: str, label: str) -> fl.PlotSeries:
        return fl.PlotSeries(value=path, label=label, timestamp_method='receiveTime')

    def plot(title: str, paths: list[fl.PlotSeries], unit: str) -> fl.PlotPanel:
        return fl.PlotPanel(title=title, config=fl.PlotConfig(
            paths=paths, show_legend=True, y_axis_label=unit, following_view_width=10.0))

    three_d = fl.ThreeDeePanel(title='arm', config=fl.ThreeDeeConfig(
        fixed_frame=WORLD_FRAME, follow_tf=WORLD_FRAME,
        topics={
            _name('arm_markers', namespace): fl.BaseRendererRosMarkerTopicSettings(
                visible=True),
            _name('robot_description', namespace): fl.BaseRendererUrdfTopicSettings(
                visible=True, control_mode='transforms', opacity=0.5),
        }))
    positions = plot('joint positions', [
        series(f'{js}.position[{i}]', f'q{i + 1}') for i in range(joints)], 'rad')
    velocities = plot('joint velocities', [
        series(f'{js}.velocity[{i}]', f'dq{i + 1}') for i in range(joints)], 'rad/s')
    strains = plot('strain', [fl.PlotSeries(value=f'{strain}.position[:]', label='strain',
                                            timestamp_method='receiveTime')], 'µε')
    health = fl.DiagnosticsSummaryPanel(title='status', config=fl.DiagnosticsSummaryConfig(
        topic_to_render=_name('status', namespace), sort_by_level=True,
        seconds_until_stale=5.0))
    right = fl.SplitContainer(direction='column', items=[
        fl.SplitItem(content=positions), fl.SplitItem(content=velocities),
        fl.SplitItem(content=strains), fl.SplitItem(content=health)])
    layout = fl.Layout(content=fl.SplitContainer(direction='row', items=[
        fl.SplitItem(proportion=3, content=three_d), fl.SplitItem(proportion=2,
                                                                   content=right)]))
    return json.dumps(json.loads(layout.to_json()), indent=2, sort_keys=True,
                      ensure_ascii=False) + '\n'
