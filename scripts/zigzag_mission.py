#!/usr/bin/env python3
"""Writes bench/missions.cc's zigzag survey (ZigzagMission) as a PlanRequest JSON mission file,
for bench_load and the CLI: python3 scripts/zigzag_mission.py WAYPOINTS > FILE"""
import json
import math
import sys


def point(i):
    return 12.0 * i, 0.0 if i == 0 else 10.0 * (i % 2) + 2.0 * math.sin(1.7 * i)


def mission(waypoint_count):
    last = waypoint_count + 1  # the goal
    poses = []
    for i in range(last + 1):
        x_m, y_m = point(i)
        heading_deg = 0.0
        if i > 0:
            next_x_m, next_y_m = point(i + 1)
            previous_x_m, previous_y_m = point(i - 1)
            heading_deg = math.degrees(math.atan2(next_y_m - previous_y_m, next_x_m - previous_x_m))
        poses.append({"x_m": x_m, "y_m": y_m, "heading_deg": heading_deg})
    return {
        "request_id": f"zigzag-{waypoint_count}",
        "start": poses[0],
        "waypoints": [{"pose": pose} for pose in poses[1:last]],
        "goal": poses[last],
        "vehicle": {"speed_m_s": 1.0, "max_lateral_accel_deg_s2": 30.0},
        "options": {"algorithm": "ALGORITHM_MSPDDP", "steps_per_segment": 180},
    }


if __name__ == "__main__":
    if len(sys.argv) != 2 or not sys.argv[1].isdigit() or int(sys.argv[1]) < 1:
        sys.exit("usage: zigzag_mission.py WAYPOINTS (a positive integer)")
    json.dump(mission(int(sys.argv[1])), sys.stdout, indent=2)
    print()
