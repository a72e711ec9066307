"""The bag and metrics cores never import rclpy (they run in batch jobs without ROS)."""
from __future__ import annotations

import subprocess
import sys

CODE = '''
import sys
import flexarm_nodes.bag.writer, flexarm_nodes.bag.reader, flexarm_nodes.bag.recover
import flexarm_nodes.bag.recording, flexarm_nodes.bag.playback
import flexarm_nodes.metrics.modal_id, flexarm_nodes.metrics.run_metrics
from flexarm_nodes.bag.msgdefs import message_definition, type_hash
message_definition('sensor_msgs/msg/JointState'); type_hash('sensor_msgs/msg/Imu')
print('rclpy' in sys.modules)
'''


def test_bag_and_metrics_cores_do_not_import_rclpy():
    out = subprocess.run([sys.executable, '-c', CODE], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == 'False'
