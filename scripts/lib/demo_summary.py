#!/usr/bin/env python3
"""demo_summary.py RIG_DIR OUT_DIR MAP [--json]: scripts/demo's closing summary, in plain words
(with --json: the same figures as ONE JSON object, scripts/eval demo).

Reads what the demo's steps wrote: RIG_DIR/rig-sim.json, calibration.json, map.json,
OUT_DIR/fleet.json (tests/fleet_run.sh) and render.json (fleet-render --json). A missing
or unreadable file is said, not fatal: the summary then shows what there is."""
import json
import os
import sys


def load(path):
    """The file as one JSON object, or else its last line as one (a tool's stdout)."""
    try:
        with open(path) as f:
            text = f.read()
        try:
            return json.loads(text)
        except ValueError:
            return json.loads(text.strip().splitlines()[-1])
    except (OSError, ValueError, IndexError) as e:
        print(f"  ({os.path.basename(path)}: not readable: {e})")
        return None


def elsewhere_text(robot):
    n = robot.get("goals_elsewhere")
    return "" if n is None else f" ({n} of them while more than 0.5 m from where it believed it was)"


def figures(rig, out, which):
    """The summary's numbers: calibration errors, map, tasks, each robot's localization."""
    cal, m, f, r = (load(os.path.join(d, n)) for d, n in
                    ((rig, "calibration.json"), (rig, "map.json"), (out, "fleet.json"), (out, "render.json")))
    k = (cal or {}).get("kinematics", {})
    sonars = [x for x in (cal or {}).get("sonars", []) if "error_m" in x]
    return {
        "map": which,
        "wheel_err_pct_max": max((k[n]["error_pct"] for n in ("wheel_radius_left_m", "wheel_radius_right_m") if n in k),
                                 default=None),
        "baseline_err_pct": k.get("baseline_m", {}).get("error_pct"),
        "sonars_calibrated": len(sonars),
        "sonars_total": len((cal or {}).get("sonars", [])),
        "sonar_pos_err_m_max": max((x["error_m"] for x in sonars), default=None),
        "sonar_ang_err_deg_max": max((x["error_deg"] for x in sonars), default=None),
        "map_occupied_cells": (m or {}).get("map", {}).get("occupied_cells"),
        **{key: (f or {}).get(key) for key in ("tasks", "tasks_done", "tasks_failed", "deadlocks", "unfinished", "wall_collisions",
                                                  "robot_collisions", "mean_task_s", "sim_s", "wall_s")},
        # Goals an agent reported reached while truly > 0.5 m from where it believed it was.
        "goals_elsewhere": sum(v.get("goals_elsewhere", 0) for v in (r or {}).get("robots", {}).values()),
        "robots": {rid: {"localized_fraction": v.get("localized_fraction"),
                         "mean_error_localized_m": v.get("mean_error_localized_m"), "goals": v.get("goals"),
                         "goals_elsewhere": v.get("goals_elsewhere")}
                   for rid, v in sorted((r or {}).get("robots", {}).items())},
    }


def main():
    args = [a for a in sys.argv[1:] if a != "--json"]
    if len(args) != 3:
        sys.exit("usage: demo_summary.py RIG_DIR OUT_DIR rig|truth [--json]")
    rig, out, which = args
    if "--json" in sys.argv:
        print(json.dumps(figures(rig, out, which)))
        return
    print("== sonarfleet demo summary")
    sim = load(os.path.join(rig, "rig-sim.json"))
    if sim:
        print(f"rig drives (simulated): calibration {sim['calibration_sim_s']:.0f} s, survey {sim['survey_m']:.0f} m "
              f"in {sim['survey_sim_s']:.0f} s ({sim['survey_goals_reached']}/{sim['survey_goals']} survey goals), "
              f"{sim['collisions']} collisions")
    fig = figures(rig, out, which)
    line = "calibration of 'ref' against the simulator's truth:"
    if fig["wheel_err_pct_max"] is not None:
        line += f" wheel radii {fig['wheel_err_pct_max']:.3f} % off, baseline {fig['baseline_err_pct']:.3f} % off;"
    if fig["sonars_calibrated"]:
        line += (f" {fig['sonars_calibrated']}/{fig['sonars_total']} sonars within "
                 f"{fig['sonar_pos_err_m_max'] * 100:.2f} cm / {fig['sonar_ang_err_deg_max']:.2f} deg")
    print(line)
    m = load(os.path.join(rig, "map.json"))
    if m:
        g = m["map"]
        print(f"map: {g['width']} x {g['height']} cells of {g['resolution_m']} m, {g['occupied_cells']} occupied, "
              f"from {m['readings']} readings along {m['trajectory_length_m']:.0f} m of SLAM trajectory")
    print("the fleet worked on: " + ("the rig's sonar map (uploaded to fleet-server)" if which == "rig" else
                                     "the world's ground truth (--map truth), not the rig's map"))
    f = load(os.path.join(out, "fleet.json"))
    if f:
        print(f"tasks: {f['tasks_done']}/{f['tasks']} done, {f['tasks_failed']} failed, {f.get('unfinished', f['deadlocks'])} unfinished, {f['deadlocks']} deadlocks broken; "
              f"mean task {f['mean_task_s']} s; {f['sim_s']} s of sim time in {f['wall_s']} s; "
              f"collisions: {f['wall_collisions']} with walls, {f['robot_collisions']} between robots")
    r = load(os.path.join(out, "render.json"))
    if r:
        for rid, s in sorted(r.get("robots", {}).items()):
            err = s.get("mean_error_localized_m")
            err_text = f"{err:.2f} m" if isinstance(err, (int, float)) else "-"
            print(f"  {rid}: localized {100 * s.get('localized_fraction', 0):.0f} % of the time, mean error while "
                  f"localized {err_text}, {s.get('goals', 0)} goals reached{elsewhere_text(s)}, "
                  f"{s.get('collisions', 0)} collisions")


if __name__ == "__main__":
    main()
