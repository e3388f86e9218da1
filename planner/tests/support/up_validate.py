"""Validates plans with unified-planning's sequential plan validator, an independent check of
the planner's plans. Reads lines "DOMAIN PROBLEM PLAN" from standard input and prints, per line,
"valid" or "invalid: REASON"."""

import sys

from unified_planning.engines import ValidationResultStatus
from unified_planning.io import PDDLReader
from unified_planning.shortcuts import PlanValidator, get_environment

get_environment().credits_stream = None

for line in sys.stdin:
    if not line.strip():
        continue
    domain, problem_file, plan_file = line.split()
    try:
        reader = PDDLReader()
        problem = reader.parse_problem(domain, problem_file)
        plan = reader.parse_plan(problem, plan_file)
        with PlanValidator(problem_kind=problem.kind, plan_kind=plan.kind) as validator:
            result = validator.validate(problem, plan)
        if result.status == ValidationResultStatus.VALID:
            print("valid", flush=True)
        else:
            print(f"invalid: {result.reason} {result.inapplicable_action}", flush=True)
    except Exception as e:  # a plan it cannot read is not valid
        print(f"invalid: {type(e).__name__}: {e}".replace("\n", " "), flush=True)
