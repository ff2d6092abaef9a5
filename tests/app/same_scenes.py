"""same_scenes.py A.toml B.toml: exit 0 if the two scenes hold the same keys and values but
for output.directory, a key absent from one counting as its default where the other gives
the default; else print the differences and exit 1."""
import sys
import tomllib

# Keys that may be left out for their default (lib/cdem/world/scene_def.h).
DEFAULTS = {("simulation", "max_overlap_fraction"): 0.05}


def flat(table, prefix=()):
    out = {}
    for k, v in table.items():
        if isinstance(v, dict):
            out.update(flat(v, prefix + (k,)))
        elif isinstance(v, list) and v and all(isinstance(e, dict) for e in v):
            for i, e in enumerate(v):
                out.update(flat(e, prefix + (f"{k}[{i}]",)))
        else:
            out[prefix + (k,)] = v
    return out


def load(path):
    with open(path, "rb") as f:
        scene = flat(tomllib.load(f))
    scene.pop(("output", "directory"), None)
    for k, v in DEFAULTS.items():
        scene.setdefault(k, v)
    return scene


a, b = load(sys.argv[1]), load(sys.argv[2])
diff = [f"  {'.'.join(k)}: {a.get(k)} against {b.get(k)}" for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
if diff:
    print(f"{sys.argv[1]} and {sys.argv[2]} differ:\n" + "\n".join(diff))
    sys.exit(1)
