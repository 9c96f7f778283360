"""How ``lrp run`` hands arguments through to ROS: ``--ros-args ...`` (ROS 2) and
remappings ``name:=value`` (ROS 1), taken out before click parses the rest.

Everything after ``--ros-args`` (up to a lone ``--``) goes to rclpy unchanged; each other
argument containing ``:=`` is a ROS 1 remapping. Both land in ``ctx.meta``.
"""

from __future__ import annotations

from typing import Any

import click

ROS_ARGS = "lrp.ros_args"
REMAPS = "lrp.remaps"


class RosArgsCommand(click.Command):
    """A click command that first takes out the ROS pass-through arguments."""

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        rest: list[str] = []
        ros_args: list[str] = []
        remaps: list[str] = []
        words = iter(args)
        for word in words:
            if word == "--ros-args":
                for inner in words:
                    if inner == "--":
                        break
                    ros_args.append(inner)
            elif ":=" in word and not word.startswith("-"):
                remaps.append(word)
            else:
                rest.append(word)
        ctx.meta[ROS_ARGS] = tuple(ros_args)
        ctx.meta[REMAPS] = tuple(remaps)
        return super().parse_args(ctx, rest)


def passed_through() -> tuple[tuple[str, ...], tuple[str, ...]]:
    """The ``--ros-args`` words and the ROS 1 remappings of the current command."""
    meta: dict[str, Any] = click.get_current_context().meta
    return meta.get(ROS_ARGS, ()), meta.get(REMAPS, ())


def sim_time_in(ros_args: tuple[str, ...]) -> bool:
    """Whether ``-p use_sim_time:=true`` is among the ROS 2 arguments."""
    words = list(ros_args)
    return any(word in ("-p", "--param") and i + 1 < len(words)
               and words[i + 1].replace(" ", "").lower() == "use_sim_time:=true"
               for i, word in enumerate(words))
