#!/usr/bin/env python3
"""Leave-one-image-out accuracy of the segcomp-abw preset (issue 17).

For each of the ABW images in DATA_DIR: the grid point that does best on the other images
(most correct detections, then fewest over- plus under-segmentations, then least noise, then
the grid's order) is scored on the one left out; and, since points often tie, the mean over
the tied points too. The sum over the folds is what to expect on
images the preset was not tuned on; the full-set scores of the preset itself are printed
beside it.

The grid is the one of the earlier cross-validation (docs/BENCHMARK.md): cells of 7 or 8 px,
15, 20 or 25 deg, more than 5, 6 or 8 cells, pixels within 2.5 or 3 sigma; 36 points, each
one `planegrip eval-segcomp --preset segcomp-abw --detector GRID.yaml --json`.

Usage: scripts/segcomp-loo.py BIN DATA_DIR [--tolerance T]
"""
import argparse
import itertools
import json
import os
import subprocess
import sys
import tempfile

GRID = {
    "cell_size_px": [7, 8],
    "normal_tolerance_deg": [15, 20, 25],
    "max_noise_cells": [5, 6, 8],
    "pixel_distance_sigmas": [2.5, 3.0],
}


def evaluate(binary, data, tolerance, settings, workdir):
    """Per image (correct, over, under, noise, truth) for one grid point, or the preset."""
    args = [binary, "eval-segcomp", data, "--preset", "segcomp-abw", "--tolerance", str(tolerance)]
    if settings:
        yaml_path = os.path.join(workdir, "grid.yaml")
        with open(yaml_path, "w") as f:
            f.write("detector:\n")
            for key, value in settings.items():
                f.write(f"  {key}: {value}\n")
        args += ["--detector", yaml_path]
    json_path = os.path.join(workdir, "scores.json")
    args += ["--json", json_path]
    subprocess.run(args, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(json_path) as f:
        images = json.load(f)["images"]
    return {im["image"]: (im["correct"], im["over"], im["under"], im["noise"], im["truth_regions"])
            for im in images}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("binary")
    parser.add_argument("data")
    parser.add_argument("--tolerance", type=float, default=0.8)
    opts = parser.parse_args()
    points = [dict(zip(GRID, values)) for values in itertools.product(*GRID.values())]
    with tempfile.TemporaryDirectory() as workdir:
        preset = evaluate(opts.binary, opts.data, opts.tolerance, None, workdir)
        scores = [evaluate(opts.binary, opts.data, opts.tolerance, p, workdir) for p in points]
    images = sorted(preset)

    def total(score, names):
        correct = sum(score[n][0] for n in names)
        splits = sum(score[n][1] + score[n][2] for n in names)
        noise = sum(score[n][3] for n in names)
        return correct, splits, noise

    def rank(i, names):
        correct, splits, noise = total(scores[i], names)
        return (-correct, splits, noise, i)

    truth = sum(preset[n][4] for n in images)
    fold_correct = fold_splits = fold_noise = 0
    # Where several grid points tie on the other images, the first in the grid's order is
    # chosen; the mean over the tied points is reported too (what a choice among them gives
    # on average).
    mean_correct = mean_splits = mean_noise = 0.0
    print(f"{'left out':14} {'chosen on the others':58} correct over+under noise ties")
    for held in images:
        others = [n for n in images if n != held]
        best = min(range(len(points)), key=lambda i: rank(i, others))
        tied = [i for i in range(len(points)) if rank(i, others)[:3] == rank(best, others)[:3]]
        correct, over, under, noise, regions = scores[best][held]
        fold_correct += correct
        fold_splits += over + under
        fold_noise += noise
        mean_correct += sum(scores[i][held][0] for i in tied) / len(tied)
        mean_splits += sum(scores[i][held][1] + scores[i][held][2] for i in tied) / len(tied)
        mean_noise += sum(scores[i][held][3] for i in tied) / len(tied)
        chosen = ", ".join(f"{k}={v}" for k, v in points[best].items())
        print(f"{held:14} {chosen:58} {correct:3}/{regions:<3} {over + under:5} {noise:5} "
              f"{len(tied):4}")
    n = len(images)
    p_correct, p_splits, p_noise = total(preset, images)
    print(f"leave-one-out: {100.0 * fold_correct / truth:.1f} % of {truth} correct, "
          f"over + under {fold_splits / n:.2f}, noise {fold_noise / n:.2f} per image")
    print(f"the same, averaged over each fold's tied grid points: "
          f"{100.0 * mean_correct / truth:.1f} %, over + under {mean_splits / n:.2f}, "
          f"noise {mean_noise / n:.2f} per image")
    print(f"the preset on all {n}: {100.0 * p_correct / truth:.1f} %, over + under "
          f"{p_splits / n:.2f}, noise {p_noise / n:.2f} per image")
    return 0


if __name__ == "__main__":
    sys.exit(main())
