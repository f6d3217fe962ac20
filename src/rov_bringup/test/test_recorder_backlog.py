"""
The recorder keeps every sample when it falls behind the graph (a busy host, rclpy's executor).

On rclpy the runner's recorder costs ~65 us a sample and gets a seventh of the two CPUs beside six
node processes: in a per-node paper run it fell seconds behind the lockstep graph, and its queues,
then 1000 samples deep, dropped 2-7 % of every per-step topic (CI, and 3 runs of 3 here).
"""

from rov_bringup.recorder import GraphRecorder
from rov_bringup.run_graph import drain
from rov_msgs_py import convert, ros, topics
from rov_msgs_py.msg import Float64MultiArray
from rov_msgs_py.qos import COMMAND_QOS

BACKLOG = 5000
"""Samples published before the recorder takes any: 25 s of a 200 Hz topic, 12 s of the rclpy
per-node paper run (430 steps/s)."""


def test_a_recorder_behind_by_seconds_of_the_graph_loses_no_sample(context):
    node = ros.create_node('truth_source', context=context)
    recorder = GraphRecorder(context=context)
    executor = ros.executors.SingleThreadedExecutor(context=context)
    executor.add_node(recorder)
    try:
        pub = node.create_publisher(Float64MultiArray, topics.SIM_TRUTH, COMMAND_QOS)
        for _ in range(100):  # discovery of the recorder's subscription
            if pub.get_subscription_count() > 0:
                break
            executor.spin_once(timeout_sec=0.05)
        assert pub.get_subscription_count() == 1
        width = len(topics.TRUTH_LAYOUT)
        for k in range(BACKLOG):
            pub.publish(convert.array_msg([0.0] * (width - 1) + [k * 0.005], topics.TRUTH_LAYOUT))
        drain(executor, recorder, quiet_s=0.2)
        assert recorder.counts[topics.SIM_TRUTH] == BACKLOG
        assert recorder.elapsed == (BACKLOG - 1) * 0.005
    finally:
        executor.remove_node(recorder)
        recorder.destroy_node()
        node.destroy_node()
