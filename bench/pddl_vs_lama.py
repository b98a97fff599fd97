#!/usr/bin/env python3
"""mobimo's PDDL planner beside Fast Downward's LAMA on a folder of IPC problems, every plan of
both checked by VAL. Neither peer is part of mobimo: build them outside the repository and pass
their paths (docs/assist.md, "Side by side with LAMA and VAL").

Per problem, in this order and in the same process tree: `mobimo pddl bench DIR --filter
DOMAIN/PROBLEM` (our validator on every plan), then `fast-downward.py --alias lama-first` with the
same time limit (wall time includes its translator), then VAL's Validate on each plan written.

  bench/pddl_vs_lama.py --mobimo build/bin/mobimo --fd PEERS/downward/fast-downward.py \
      --validate PEERS/VAL/build/bin/Validate --dir ../shared/data/pddl-ipc \
      --time-limit 10 --search lazy-gbfs --out /tmp/pddl-vs-lama > result.json
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time


def problems(root):
    out = []
    for domain in sorted(os.listdir(root)):
        folder = os.path.join(root, domain)
        if not os.path.isdir(folder):
            continue
        for name in sorted(os.listdir(folder)):
            if not name.endswith(".pddl") or name.startswith("domain"):
                continue
            dom = os.path.join(folder, "domain_" + name)
            if not os.path.isfile(dom):
                dom = os.path.join(folder, "domain.pddl")
            out.append((domain, name[:-5], dom, os.path.join(folder, name)))
    return out


def val_check(validate, domain, problem, plan):
    if not validate or not plan or not os.path.isfile(plan):
        return None
    r = subprocess.run([validate, domain, problem, plan], capture_output=True, text=True)
    return r.returncode == 0 and "Plan valid" in r.stdout


def plan_length(plan):
    with open(plan) as f:
        return sum(1 for line in f if line.strip().startswith("("))


def summarize(rows, args):
    both = [r for r in rows if r["mobimo"]["solved"] and r["lama"]["solved"]]
    med = lambda xs: statistics.median(xs) if xs else None
    return {
        "problems": len(rows),
        "time_limit_s": args.time_limit,
        "search": args.search,
        "mobimo_solved": sum(r["mobimo"]["solved"] for r in rows),
        "lama_solved": sum(r["lama"]["solved"] for r in rows),
        "mobimo_val_valid": sum(bool(r["mobimo"]["val"]) for r in rows),
        "mobimo_first_val_valid": sum(bool(r["mobimo"]["val_first"]) for r in rows),
        "lama_val_valid": sum(bool(r["lama"]["val"]) for r in rows),
        "both_solved": len(both),
        "mobimo_time_s_median_both": med([r["mobimo"]["time_s"] for r in both]),
        "mobimo_process_s_median_both": med([r["mobimo"]["process_s"] for r in both]),
        "mobimo_first_time_s_median_both": med([r["mobimo"]["first_time_s"] for r in both]),
        "lama_time_s_median_both": med([r["lama"]["time_s"] for r in both]),
        "length_ratio_median_both": med([r["mobimo"]["length"] / max(1, r["lama"]["length"]) for r in both]),
        "first_length_ratio_median_both": med([r["mobimo"]["first_length"] / max(1, r["lama"]["length"]) for r in both]),
        "length_sum_both": {"mobimo": sum(r["mobimo"]["length"] for r in both),
                            "mobimo_first": sum(r["mobimo"]["first_length"] for r in both),
                            "lama": sum(r["lama"]["length"] for r in both)},
        "per_problem": rows,
    }


def revalidate(args):
    with open(args.revalidate) as f:
        rows = json.load(f)["per_problem"]
    files = {(d, n): (dom, prob) for d, n, dom, prob in problems(args.dir)}
    for r in rows:
        dom, prob = files[(r["domain"], r["problem"])]
        base = os.path.join(args.out, r["domain"] + "__" + r["problem"])
        r["mobimo"]["val"] = val_check(args.validate, dom, prob, base + ".plan") if r["mobimo"]["solved"] else None
        r["mobimo"]["val_first"] = val_check(args.validate, dom, prob, base + ".first.plan") if r["mobimo"]["solved"] else None
        r["lama"]["val"] = val_check(args.validate, dom, prob, base + ".lama.plan") if r["lama"]["solved"] else None
    json.dump(summarize(rows, args), sys.stdout, indent=1)
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--mobimo", required=True)
    ap.add_argument("--fd", required=True, help="fast-downward.py")
    ap.add_argument("--validate", default="", help="VAL's Validate (empty: later, --revalidate)")
    ap.add_argument("--dir", required=True)
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--search", default="lazy-gbfs", help="mobimo's --search")
    ap.add_argument("--out", required=True, help="folder for the plans")
    ap.add_argument("--filter", default="")
    ap.add_argument("--cpu-time", action="store_true",
                    help="mobimo's limit counts CPU time, as Fast Downward's does")
    ap.add_argument("--revalidate", help="a result.json of an earlier run: only run VAL on its plans")
    args = ap.parse_args()
    if args.revalidate:
        revalidate(args)
        return
    os.makedirs(args.out, exist_ok=True)
    rows = []
    for domain, name, dom, prob in problems(args.dir):
        key = domain + "/" + name
        if args.filter and args.filter not in key:
            continue
        row = {"domain": domain, "problem": name}
        # mobimo
        t0 = time.monotonic()
        r = subprocess.run([args.mobimo, "pddl", "bench", args.dir, "--filter", key, "--json",
                            "--time-limit", str(args.time_limit), "--search", args.search,
                            "--plans", args.out] + (["--cpu-time"] if args.cpu_time else []),
                           capture_output=True, text=True)
        wall = time.monotonic() - t0
        ours = json.loads(r.stdout)["per_problem"][0] if r.returncode == 0 else {}
        base = os.path.join(args.out, domain + "__" + name)
        row["mobimo"] = {
            "solved": ours.get("solved", False), "valid": ours.get("valid", False),
            "length": ours.get("length", 0), "cost": ours.get("cost", 0),
            "time_s": ours.get("time_s"), "first_time_s": ours.get("first_time_s"),
            "first_length": ours.get("first_length", 0), "process_s": wall,
            "val": val_check(args.validate, dom, prob, base + ".plan"),
            "val_first": val_check(args.validate, dom, prob, base + ".first.plan"),
            "error": ours.get("error", "")}
        # LAMA (first plan), same limit; its wall time includes the translator
        lama_plan = base + ".lama.plan"
        if os.path.exists(lama_plan):
            os.remove(lama_plan)
        t0 = time.monotonic()
        subprocess.run([sys.executable, args.fd, "--alias", "lama-first", "--overall-time-limit",
                        "%gs" % args.time_limit, "--plan-file", lama_plan, dom, prob],
                       capture_output=True, text=True, cwd=args.out)
        wall = time.monotonic() - t0
        solved = os.path.isfile(lama_plan)
        row["lama"] = {"solved": solved, "time_s": wall,
                       "length": plan_length(lama_plan) if solved else 0,
                       "val": val_check(args.validate, dom, prob, lama_plan)}
        print("%-40s mobimo %s %5.2f s %3s steps | lama %s %5.2f s %3s steps" % (
            key, "ok " if row["mobimo"]["solved"] else "-- ", row["mobimo"]["time_s"] or 0,
            row["mobimo"]["length"], "ok " if solved else "-- ", wall, row["lama"]["length"]),
            file=sys.stderr)
        rows.append(row)
    summary = summarize(rows, args)
    json.dump(summary, sys.stdout, indent=1)
    print()


if __name__ == "__main__":
    main()
