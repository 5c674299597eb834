"""Reads the metric names, label matchers and grouping labels a Grafana
dashboard's PromQL queries use (for tests/ecosystem/dashboard_test.py and
prometheus_test.py). No PromQL parser is packaged for Python, so this is a
small tokenizer: enough for selectors, aggregations and functions."""

import json
import re

# Grafana's built-in variables, replaced so the text is plain PromQL.
GRAFANA_VARIABLES = {
    "$__rate_interval": "1m",
    "$__interval": "1m",
    "$__range": "5m",
}
KEYWORDS = {"by", "without", "on", "ignoring", "group_left", "group_right",
            "bool", "offset", "and", "or", "unless", "inf", "nan", "atan2"}
# Series Prometheus itself adds for every target, and the target labels.
PROMETHEUS_SERIES = {"up", "scrape_duration_seconds", "scrape_samples_scraped"}
TARGET_LABELS = {"job", "instance"}

_GROUPING = re.compile(
    r"\b(by|without|on|ignoring|group_left|group_right)\s*\(([^)]*)\)")
_SELECTOR = re.compile(r"(?<![\w:.$])([a-zA-Z_:][\w:]*)?\s*\{([^}]*)\}")
_MATCHER = re.compile(r'\s*([a-zA-Z_]\w*)\s*(=~|!~|!=|=)\s*"((?:[^"\\]|\\.)*)"'
                      r"\s*,?")
_NAME = re.compile(r"(?<![\w:.$])([a-zA-Z_:][\w:]*)(?![\w:])")


def plain_promql(expr, variables=None):
    """`expr` with Grafana's variables replaced (dashboard variables -> .*)."""
    for name, value in GRAFANA_VARIABLES.items():
        expr = expr.replace(name, value)
    for name, value in (variables or {}).items():
        expr = expr.replace("$" + name, value)
    return re.sub(r"\$\w+", ".*", expr)


def parse(expr):
    """-> (selectors [(metric, [(label, op, value)])], grouping labels)."""
    expr = plain_promql(expr)
    grouping = set()
    for _, labels in _GROUPING.findall(expr):
        grouping |= {l.strip() for l in labels.split(",") if l.strip()}
    rest = _GROUPING.sub(" ", expr)
    selectors = []

    def take(match):
        matchers, body = [], match.group(2)
        position = 0
        while position < len(body.strip()):
            m = _MATCHER.match(body, position)
            if not m:
                raise ValueError(f"cannot read matchers {{{body}}} in {expr}")
            matchers.append((m.group(1), m.group(2), m.group(3)))
            position = m.end()
        name = match.group(1) or dict(
            (l, v) for l, _, v in matchers).get("__name__", "")
        selectors.append((name, matchers))
        return " "

    rest = _SELECTOR.sub(take, rest)
    rest = re.sub(r"\[[^\]]*\]", " ", rest)       # ranges [1m]
    rest = re.sub(r'"(?:[^"\\]|\\.)*"', " ", rest)  # string arguments
    for match in _NAME.finditer(rest):
        name = match.group(1)
        following = rest[match.end():].lstrip()
        if name in KEYWORDS or following.startswith("("):
            continue  # function, aggregation or keyword
        selectors.append((name, []))
    return selectors, grouping


def panels(dashboard):
    """Every panel, rows' nested panels included."""
    for panel in dashboard.get("panels", []):
        yield panel
        yield from panel.get("panels", [])


def expressions(dashboard):
    """[(panel title, expr)] of every query in the dashboard."""
    found = []
    for panel in panels(dashboard):
        for target in panel.get("targets", []):
            if target.get("expr"):
                found.append((panel.get("title", ""), target["expr"]))
    return found


def load(path):
    with open(path, encoding="utf-8") as f:
        return json.load(f)


def problems(exprs, samples):
    """What `exprs` [(title, expr)] query that `samples` (a parsed /metrics
    scrape) do not have: unknown metric names, labels a metric lacks, label
    values no series has, grouping labels none of the expression's metrics
    has."""
    labels_of = {}
    for name, labels, _ in samples:
        entry = labels_of.setdefault(name, {})
        for label, value in labels.items():
            entry.setdefault(label, set()).add(value)
    found = []
    for title, expr in exprs:
        try:
            selectors, grouping = parse(expr)
        except ValueError as error:
            found.append(f"{title}: {error}")
            continue
        if not selectors:
            found.append(f"{title}: no metric in {expr}")
        available = set(TARGET_LABELS)
        for name, matchers in selectors:
            if name in PROMETHEUS_SERIES:
                available |= {l for l, _, _ in matchers}
                continue
            if name not in labels_of:
                found.append(f"{title}: metric {name} is not exported by ikd "
                             f"(in {expr})")
                continue
            known = labels_of[name]
            available |= set(known)
            for label, op, value in matchers:
                if label in TARGET_LABELS or label == "__name__":
                    continue
                if label not in known:
                    found.append(f"{title}: {name} has no label {label} "
                                 f"(has {sorted(known)})")
                elif op in ("=", "!=") and value not in known[label]:
                    found.append(f"{title}: no {name} series has "
                                 f'{label}="{value}" (values: '
                                 f"{sorted(known[label])})")
        for label in sorted(grouping - available):
            found.append(f"{title}: groups by {label}, which none of its "
                         f"metrics has (in {expr})")
    return found
