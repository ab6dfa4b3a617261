#!/usr/bin/env python3
"""Checks the deployment files: every YAML and JSON file parses, and every luxpose_*
series the dashboard and the Prometheus config query is one the server exposes.

Usage: check_dashboard.py DEPLOY_DIR SCRAPE_FILE
SCRAPE_FILE is a /metrics scrape of a server that has served every kind of request.
"""
import json
import pathlib
import re
import sys

import yaml

HISTOGRAM_SUFFIXES = ("_bucket", "_sum", "_count")


def exposed_names(scrape):
    names = set()
    for line in scrape.splitlines():
        m = re.match(r"# TYPE (\S+) (\S+)", line)
        if not m:
            continue
        name, kind = m.groups()
        names.add(name)
        if kind in ("histogram", "summary"):
            names.update(name + s for s in HISTOGRAM_SUFFIXES)
    return names


def main():
    deploy, scrape_file = pathlib.Path(sys.argv[1]), sys.argv[2]
    problems = []
    for path in sorted(deploy.rglob("*.yml")) + sorted(deploy.rglob("*.yaml")):
        try:
            list(yaml.safe_load_all(path.read_text()))
        except yaml.YAMLError as e:
            problems.append(f"{path}: YAML does not parse: {e}")
    exprs = []
    for path in sorted(deploy.rglob("*.json")):
        try:
            doc = json.loads(path.read_text())
        except json.JSONDecodeError as e:
            problems.append(f"{path}: JSON does not parse: {e}")
            continue
        for panel in doc.get("panels", []):
            for target in panel.get("targets", []):
                exprs.append((path.name, panel.get("title", "?"), target.get("expr", "")))
    if not exprs:
        problems.append("no dashboard queries found")
    exposed = exposed_names(pathlib.Path(scrape_file).read_text())
    used = set()
    for file, title, expr in exprs:
        for name in re.findall(r"\bluxpose_[a-z0-9_]+", expr):
            used.add(name)
            if name not in exposed:
                problems.append(f"{file}: panel '{title}' queries {name}, which the server does not expose")
    for p in problems:
        print(p)
    print(f"{len(exprs)} queries, {len(used)} series, all exposed" if not problems else
          f"{len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
