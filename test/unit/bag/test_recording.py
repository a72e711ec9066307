"""Recording logic without ROS: topic filter, QoS request, stamps, loss estimate."""
from __future__ import annotations

import pytest

from flexarm_nodes.bag.interfaces import QosProfile
from flexarm_nodes.bag.msgdefs import message_definition
from flexarm_nodes.bag.recording import (
    TopicFilter,
    TopicStats,
    cdr_stamp_ns,
    request_qos,
    stamp_first,
)
from flexarm_nodes.errors import ConfigError


def test_filter_includes_then_excludes():
    f = TopicFilter(include='flexarm', exclude='status$')
    assert f.matches('/flexarm/strain') and not f.matches('/flexarm/status')
    assert not f.matches('/rosout')
    with pytest.raises(ConfigError, match='not a valid regular expression'):
        TopicFilter(include='(')


def test_qos_request_matches_every_offer():
    rel, be = QosProfile(), QosProfile(reliability='best_effort')
    latched = QosProfile(durability='transient_local')
    assert request_qos([rel, rel]).reliability == 'reliable'
    assert request_qos([rel, be]).reliability == 'best_effort'
    assert request_qos([latched]).durability == 'transient_local'
    assert request_qos([latched, rel]).durability == 'volatile'
    assert request_qos([rel], depth=10).depth == 100


def test_stamp_is_read_from_cdr_of_stamped_types(joint_state_cdr):
    assert stamp_first(message_definition('sensor_msgs/msg/JointState'))
    assert stamp_first(message_definition('rosgraph_msgs/msg/Clock'))
    assert not stamp_first(message_definition('std_msgs/msg/String'))
    data, ns = joint_state_cdr(1234)
    assert cdr_stamp_ns(data) == ns == 2_468_000_000


def test_loss_estimate_counts_missing_steps_of_a_periodic_stream():
    st = TopicStats()
    stamps = [k * 2_000_000 for k in range(100) if k not in (50, 51, 70)]
    for s in stamps + stamps[-5:]:  # repeats (lockstep resends) are not losses
        st.observe_stamp(s)
    assert st.gaps == 3 and st.lost == 0


def test_irregular_stream_is_not_counted_as_loss():
    st = TopicStats()
    for s in [1, 5, 6, 30, 31, 90, 200, 201, 400, 1000] * 1:
        st.observe_stamp(s * 1_000_000)
    assert st.gaps == 0


def test_hidden_topics_are_not_wanted(tmp_path):
    from flexarm_nodes.bag.recording import RecordSession

    s = RecordSession(tmp_path / 'b')
    assert s.wants('/flexarm/strain')
    assert not s.wants('/flexarm/_hidden') and not s.wants('/_action/x')
    s.close()
