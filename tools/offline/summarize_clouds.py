#!/usr/bin/env python3
"""Percentile table of doa-offline --cloud-stats output (clouds.csv), one row per run.

usage: summarize_clouds.py NAME=DIR/clouds.csv [NAME=...]
Prints a Markdown table: p10 / p50 / p90 of the p_u cloud's RMS spread, the mean |p_z - p_u|
correction and the minor/major axis ratio of the p_u cloud (slam/cloud_statistics.h).
"""
import csv
import sys


def percentile(values, q):
    values = sorted(values)
    return values[min(len(values) - 1, int(q * (len(values) - 1) + 0.5))]


def main(args):
    if not args or any('=' not in a for a in args):
        sys.exit(__doc__)
    columns = [('motion_rms_spread_m', 's_u [m]', '{:.4f}'),
               ('mean_correction_m', 'mean |p_z - p_u| [m]', '{:.4f}'),
               ('motion_axis_ratio', 'p_u axis ratio', '{:.3f}')]
    print('| run | updates | ' + ' | '.join(f'{title} p10 / p50 / p90' for _, title, _ in columns)
          + ' |')
    print('|---|---|' + '---|' * len(columns))
    for arg in args:
        name, path = arg.split('=', 1)
        try:
            with open(path, newline='') as f:
                rows = list(csv.DictReader(f))
        except OSError as e:
            sys.exit(f'summarize_clouds: {path}: {e.strerror}')
        if not rows:
            print(f'| {name} | 0 |' + ' – |' * len(columns))
            continue
        cells = []
        for key, _, fmt in columns:
            try:
                values = [float(r[key]) for r in rows]
            except (KeyError, ValueError):
                sys.exit(f'summarize_clouds: {path}: column {key} missing or not numeric')
            cells.append(' / '.join(fmt.format(percentile(values, q)) for q in (0.1, 0.5, 0.9)))
        print(f'| {name} | {len(rows)} | ' + ' | '.join(cells) + ' |')


if __name__ == '__main__':
    main(sys.argv[1:])
