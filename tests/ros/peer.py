"""A separate ROS process for the tests: ``python peer.py VERSION ROLE ARGS...``.

Roles: ``echo TOPIC`` prints every Twist on TOPIC as a JSON line; ``publish TOPIC VALUE``
publishes std_msgs/Int32 VALUE at 20 Hz; ``service NAME`` serves a request-echoing service;
``fibonacci NAME`` serves test_msgs/action/Fibonacci (ROS 2); ``count NAME`` serves
actionlib/TestAction (ROS 1: feedback 1..goal, then result goal * 10). Plain rclpy / rospy only, so
it checks lrp from the outside. Prints ``ready`` once set up; stops on SIGTERM.
"""

from __future__ import annotations

import json
import signal
import sys
import threading
import time

stop = threading.Event()
signal.signal(signal.SIGTERM, lambda *_: stop.set())


def say(data: object) -> None:
    print(json.dumps(data), flush=True)


def ros2(role: str, args: list[str]) -> None:
    import rclpy
    from rclpy.executors import ExternalShutdownException, MultiThreadedExecutor

    rclpy.init()
    node = rclpy.create_node(f"peer_{role}")
    if role == "echo":
        from geometry_msgs.msg import Twist

        def echo(m: Twist) -> None:
            say({"linear": [m.linear.x, m.linear.y, m.linear.z],
                 "angular": [m.angular.x, m.angular.y, m.angular.z]})

        node.create_subscription(Twist, args[0], echo, 10)
    elif role == "publish":
        from std_msgs.msg import Int32

        publisher = node.create_publisher(Int32, args[0], 10)
        node.create_timer(0.05, lambda: publisher.publish(Int32(data=int(args[1]))))
    elif role == "service":
        from test_msgs.srv import BasicTypes

        def serve(request: BasicTypes.Request, response: BasicTypes.Response) -> object:
            response.int32_value = request.int32_value * 2
            response.string_value = f"got {request.string_value}"
            return response

        node.create_service(BasicTypes, args[0], serve)
    elif role == "fibonacci":
        from rclpy.action import ActionServer
        from test_msgs.action import Fibonacci

        def execute(goal_handle: object) -> Fibonacci.Result:
            order = goal_handle.request.order
            sequence = [0, 1]
            for _ in range(1, order):
                sequence.append(sequence[-1] + sequence[-2])
                feedback = Fibonacci.Feedback()
                feedback.sequence = sequence
                goal_handle.publish_feedback(feedback)
                time.sleep(0.02)
            goal_handle.succeed()
            result = Fibonacci.Result()
            result.sequence = sequence
            return result

        ActionServer(node, Fibonacci, args[0], execute)
    executor = MultiThreadedExecutor()
    executor.add_node(node)
    spinner = threading.Thread(target=lambda: _spin(executor, ExternalShutdownException))
    spinner.start()
    say("ready")
    stop.wait()
    rclpy.shutdown()
    spinner.join()
    node.destroy_node()


def _spin(executor: object, shutdown: type) -> None:
    try:
        executor.spin()
    except shutdown:
        pass


def ros1(role: str, args: list[str]) -> None:
    import rospy

    rospy.init_node(f"peer_{role}", anonymous=True, disable_signals=True)
    if role == "echo":
        from geometry_msgs.msg import Twist

        def echo(m: Twist) -> None:
            say({"linear": [m.linear.x, m.linear.y, m.linear.z],
                 "angular": [m.angular.x, m.angular.y, m.angular.z]})

        rospy.Subscriber(args[0], Twist, echo)
    elif role == "publish":
        from std_msgs.msg import Int32

        publisher = rospy.Publisher(args[0], Int32, queue_size=10)

        def loop() -> None:
            while not stop.wait(0.05):
                publisher.publish(Int32(data=int(args[1])))

        threading.Thread(target=loop, daemon=True).start()
    elif role == "service":
        from std_srvs.srv import SetBool, SetBoolResponse

        rospy.Service(args[0], SetBool,
                      lambda request: SetBoolResponse(success=not request.data,
                                                      message=f"got {request.data}"))
    elif role == "count":
        import actionlib
        from actionlib.msg import TestAction, TestFeedback, TestResult

        def execute(goal: object) -> None:
            for i in range(1, goal.goal + 1):
                server.publish_feedback(TestFeedback(feedback=i))
                time.sleep(0.02)
            server.set_succeeded(TestResult(result=goal.goal * 10))

        server = actionlib.SimpleActionServer(args[0], TestAction, execute, auto_start=False)
        server.start()
    say("ready")
    stop.wait()
    rospy.signal_shutdown("peer done")


if __name__ == "__main__":
    version, role, *rest = sys.argv[1:]
    (ros2 if version == "2" else ros1)(role, rest)
