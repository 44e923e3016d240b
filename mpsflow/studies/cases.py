"""Parameter studies: the case list of a workflow configuration (config/config.yaml).

A study names a base case file, one parameter and its values.  Parameters are
configuration keys, plus `mu_ratio` (sets mu1 = mu_ratio * mu2 of the base case).
Case names are built from the values as written (format_value), so they are stable:
no 0.30000000000000004.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..config import KEYS, ConfigError, config_from_sources, load_yaml


@dataclass(frozen=True)
class Case:
    study: str
    name: str
    base: str
    parameter: str
    value: object
    overrides: tuple  # ((key, value), ...)
    method: str = ""  # speed-accuracy study: the method's name
    record_divergence: bool = False  # a divergence is the study's outcome, not an error

    @property
    def path(self) -> str:
        return f"results/runs/{self.study}/{self.name}.nc"


def format_value(value) -> str:
    """Stable text of a parameter value: 12500, 0.3, 0.4185, 1e-05."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, int):
        return str(value)
    return f"{float(value):.10g}"


# study parameters that are not configuration keys: what each sets
DERIVED = {"mu_ratio": ("1", "viscosity ratio mu1/mu2 (sets mu1 from the case's mu2)"),
           "u_inlet": ("m s-1", "plug velocity of both liquids at the inlet (sets u1_inlet "
                                "and u2_inlet)")}


def case_overrides(parameter, value, base_path, extra: dict):
    over = dict(extra)
    if parameter == "mu_ratio":
        base = load_yaml(base_path)
        mu2 = over.get("mu2", base.get("mu2", KEYS["mu2"].default))
        over["mu1"] = float(value) * float(mu2)
    elif parameter == "u_inlet":
        over["u1_inlet"] = over["u2_inlet"] = float(value)
    else:
        over[parameter] = value
    return tuple(sorted(over.items()))


# the main job runs "studies"; the others are the extra targets (config/config.yaml)
STUDY_GROUPS = ("studies", "robustness", "persistence", "courant", "convergence")


def all_studies(config: dict) -> dict:
    """Every study of the configuration, whichever group it belongs to."""
    out = {}
    for group in STUDY_GROUPS:
        out.update(config.get(group) or {})
    return out


def cases(config: dict, root=None) -> list[Case]:
    """Every (study, value) of the workflow configuration; base paths relative to root."""
    out = []
    extra = config.get("overrides", {}) or {}
    # the paper's studies must run; in the extra targets (other flow rates, ratios, time
    # steps) a divergence is a finding, recorded in the table with its cause
    recorded = {study for group in STUDY_GROUPS[1:] for study in (config.get(group) or {})}
    for study, spec in all_studies(config).items():
        fixed = {**extra, **(spec.get("fixed", {}) or {})}
        base = spec["base"]
        if root is not None and not Path(base).is_absolute():
            base = str(Path(root) / base)
        for value in spec["values"]:
            name = f"{spec['parameter']}_{format_value(value)}"
            out.append(Case(study, name, base, spec["parameter"], value,
                            case_overrides(spec["parameter"], value, base, fixed),
                            record_divergence=study in recorded))
    return out + speed_accuracy_cases(config, root)


SPEED_ACCURACY = "speed_accuracy"


def _speed_accuracy_base(config, root):
    spec = config.get(SPEED_ACCURACY) or {}
    if not spec:
        return None, None, {}
    base = spec["base"]
    if root is not None and not Path(base).is_absolute():
        base = str(Path(root) / base)
    fixed = {**(config.get("overrides", {}) or {}), **(spec.get("fixed", {}) or {})}
    return spec, base, fixed


def speed_accuracy_cases(config: dict, root=None) -> list[Case]:
    """One run per (method, W/l0) of the speed-accuracy study; a method runs at its own
    resolutions where it lists them (an expensive method only at coarse ones)."""
    spec, base, fixed = _speed_accuracy_base(config, root)
    out = []
    for method, mspec in (spec or {}).get("methods", {}).items():
        mspec = mspec or {}
        over = {**fixed, **(mspec.get("overrides", {}) or {})}
        for res in mspec.get("resolutions", spec["resolutions"]):
            out.append(Case(SPEED_ACCURACY, f"{method}_w_over_l0_{format_value(res)}", base,
                            "w_over_l0", res, case_overrides("w_over_l0", res, base, over),
                            method=method, record_divergence=True))
    return out


def speed_accuracy_reference_cases(config: dict, root=None) -> list[Case]:
    """The grid reference of the study depends on the inlet only (its rows at W/l0)."""
    spec, base, fixed = _speed_accuracy_base(config, root)
    if not spec:
        return []
    used = sorted({c.value for c in speed_accuracy_cases(config, root)})
    return [Case(SPEED_ACCURACY, f"w_over_l0_{format_value(res)}", base, "w_over_l0", res,
                 case_overrides("w_over_l0", res, base, fixed)) for res in used]


def _describe_schema(schema: dict) -> str:
    """The allowed values of a JSON-schema node, in words."""
    if "enum" in schema:
        return "one of " + ", ".join(map(str, schema["enum"]))
    kind = schema.get("type")
    if kind in ("integer", "number"):
        lo = schema.get("minimum", schema.get("exclusiveMinimum"))
        hi = schema.get("maximum", schema.get("exclusiveMaximum"))
        lb = "[" if "minimum" in schema else "("
        rb = "]" if "maximum" in schema else ")"
        what = "an integer" if kind == "integer" else "a number"
        if lo is None and hi is None:
            return what
        return f"{what} in {lb}{'-inf' if lo is None else lo}, {'inf' if hi is None else hi}{rb}"
    if kind == "array":
        items = _describe_schema(schema.get("items", {})) or "values"
        return f"a list of at least {schema.get('minItems', 0)} items, each {items}"
    if kind == "string":
        return f"a string matching {schema['pattern']}" if "pattern" in schema else "a string"
    if kind == "object":
        keys = list(schema.get("properties", {}))
        req = schema.get("required", [])
        text = "a mapping"
        if keys and schema.get("additionalProperties") is False:
            text += " with keys " + ", ".join(keys)
        if req:
            text += " (required: " + ", ".join(req) + ")"
        if schema.get("minProperties"):
            text += f" of at least {schema['minProperties']} entries"
        return text
    return ""


def schema_error_message(error) -> str:
    """One line from a jsonschema ValidationError: the key, what is wrong, what is allowed."""
    key = ".".join(str(p) for p in error.absolute_path) or "(top level)"
    allowed = _describe_schema(error.schema)
    return (f"workflow config key '{key}': {error.message}"
            + (f"; allowed: {allowed}" if allowed else ""))


WORKFLOW_SCHEMA = "workflow/schemas/config.schema.yaml"  # relative to the repository


def check_workflow_config(config: dict, root) -> list[tuple[Case, dict]]:
    """The workflow configuration against its schema (which fills in the defaults), the
    reference grids, then every case (check_cases).  Raises ConfigError with one line
    naming the key."""
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate

    try:
        validate(config, str(Path(root) / WORKFLOW_SCHEMA))
    except WorkflowError as err:
        cause = err.__context__
        raise ConfigError(schema_error_message(cause) if cause is not None
                          else str(err).splitlines()[0]) from None
    for fluids, grids in config.get("reference_rows", {}).items():
        if any(fine != 2 * coarse for coarse, fine in zip(grids, grids[1:])):
            raise ConfigError(f"workflow key 'reference_rows.{fluids}': each grid must be "
                              f"twice the one before (the observed order needs it); got "
                              f"{grids}")
    return check_cases(config, root)


def check_cases(config: dict, root=None) -> list[tuple[Case, dict]]:
    """Every case of the workflow configuration with its configuration, validated as the
    run will see it, so that a bad value stops the workflow before any job starts.
    Raises ConfigError naming the study, the case and the key."""
    found = []
    for case in cases(config, root):
        try:
            found.append((case, case_config(case)))
        except ConfigError as err:
            raise ConfigError(f"study '{case.study}', case '{case.name}': {err}") from None
    return found


def case_config(case: Case) -> dict:
    """The validated configuration of one case: its base file with the study's overrides."""
    return config_from_sources(case.base, override_strings(case))


def has_grid_reference(cfg: dict) -> bool:
    """A developing channel of equal densities has a grid reference (one fluid or two)."""
    return cfg["scene"] == "channel" and cfg["rho1"] == cfg["rho2"]


def benchmark_seconds(path) -> float:
    """Wall seconds of a job from its Snakemake benchmark TSV (column `s`)."""
    with open(path) as fh:
        header, row = fh.read().strip().splitlines()[:2]
    return float(dict(zip(header.split("\t"), row.split("\t")))["s"])


def override_strings(case: Case) -> list[str]:
    """The overrides as --set KEY=VALUE texts (values as JSON, which YAML reads)."""
    return [f"{k}={json.dumps(v)}" for k, v in case.overrides]
