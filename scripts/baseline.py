"""Builds targets of the project at another commit, for side-by-side timings (scripts/evaluate.py,
scripts/benchmarks.py): a git worktree in out/baseline-COMMIT (kept across runs), configured in Release
with that commit's own CMake files, so the baseline is that commit's code and nothing of this one."""
import os
import subprocess

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def baseline_build(commit, targets, options=()):
    """Builds `targets` (ninja target names) at `commit`; returns the build folder."""
    src = os.path.join(ROOT, "out", f"baseline-{commit}")
    build = os.path.join(src, "build")
    if not os.path.exists(src):
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--force", "--detach", src, commit], check=True,
                       capture_output=True)
    if not os.path.exists(os.path.join(build, "build.ninja")):
        subprocess.run(["cmake", "-S", src, "-B", build, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release", *options], check=True,
                       capture_output=True)
    subprocess.run(["ninja", "-C", build, *targets], check=True, capture_output=True)
    return build
