#!/usr/bin/env python3
"""How much jitter can a linear filter remove from noisy joint positions at a given MPJPE?

A bound for issue 4's stream target (jitter 5x less, at most one frame of lag, MPJPE no worse than
the raw input). For a BVH clip's joint positions (world, metres) plus Gaussian noise (sigma per
axis, seeded), it fits the least-squares optimal FIR filter of L taps, causal (or with `lookahead`
frames of the future), minimising |estimate - clean|^2 + lambda |second difference of estimate|^2
over every joint, axis and frame of a training clip, and scores it on test clips:
  jitter = mean |second difference| * fps^2 (m/s^2), as eval::jitter; "x less" = raw / filtered;
  noise jitter = the jitter of (estimate - clean), as eval::noise_jitter;
  MPJPE (mm) against the clean joints; lag = the time shift of the clean clip that best matches
  the estimate (frames, as eval::position_lag_frames), lookahead included.
Trained and scored on the same clip it is an oracle (optimistic) for any linear time-invariant
filter; trained on one clip and scored on others it is a filter one could ship.

  bench/lti_filter_bound.py CLIP.bvh --scale 0.01 [--lookahead 1]          # oracle, per tap count
  bench/lti_filter_bound.py TEST.bvh ... --train TRAIN.bvh --taps 16 --lambdas 1,3
  bench/lti_filter_bound.py TEST.bvh ... --design WALK.bvh[:SCALE],DANCE.bvh[:SCALE] [--every 4]   # from D(tau)
  bench/lti_filter_bound.py X.bvh --design WALK.bvh:SCALE,DANCE.bvh:SCALE --fit-model   # filter::MotionModel::mocap()

--design builds the filter without fitting it to any clip's samples: from the structure function
D(tau) = E|x(t + tau) - x(t)|^2 of the given clips' joints (geometric mean over the clips, lags in
seconds, log-log interpolated) and sigma, for the scored clip's fps, with sum(h) = 1, taps
max(8, 0.15 s) and lambda = fps / 30; --every N scores every N-th frame (a lower frame rate).

Needs numpy (Debian: python3-numpy). Results: docs/filtering.md ("A bound for linear filters").
"""
import argparse
import itertools
import numpy as np


def parse_bvh(path, scale):
    """Joint world positions (frames, joints, 3) in metres (file units * scale), and the fps."""
    tok = open(path).read().split()
    i, joints, stack = 0, [], []
    while tok[i] != 'MOTION':
        t = tok[i]
        if t in ('ROOT', 'JOINT', 'End'):
            joints.append({'parent': stack[-1] if stack else -1, 'offset': None, 'ch': [], 'end': t == 'End'})
            i += 2
        elif t == '{':
            stack.append(len(joints) - 1); i += 1
        elif t == '}':
            stack.pop(); i += 1
        elif t == 'OFFSET':
            joints[stack[-1]]['offset'] = np.array([float(x) for x in tok[i + 1:i + 4]]); i += 4
        elif t == 'CHANNELS':
            n = int(tok[i + 1]); joints[stack[-1]]['ch'] = tok[i + 2:i + 2 + n]; i += 2 + n
        else:
            i += 1
    frames, frame_time = int(tok[i + 2]), float(tok[i + 5])
    i += 6
    nch = sum(len(j['ch']) for j in joints)
    data = np.array([float(x) for x in tok[i:i + frames * nch]]).reshape(frames, nch)

    def rotation(axis, degrees):
        a = np.radians(degrees); c, s = np.cos(a), np.sin(a)
        r = np.tile(np.eye(3), (len(a), 1, 1))
        p, q = [(1, 2), (2, 0), (0, 1)]['XYZ'.index(axis)]
        r[:, p, p] = c; r[:, q, q] = c; r[:, p, q] = -s; r[:, q, p] = s
        return r

    pos = np.zeros((frames, len(joints), 3)); world_rot = np.zeros((frames, len(joints), 3, 3)); col = 0
    for j, joint in enumerate(joints):
        rot = np.tile(np.eye(3), (frames, 1, 1)); trans = np.tile(joint['offset'], (frames, 1))
        for ch in joint['ch']:
            v = data[:, col]; col += 1
            if ch.endswith('position'):
                trans[:, 'XYZ'.index(ch[0])] = v
            else:
                rot = rot @ rotation(ch[0], v)
        parent = joint['parent']
        if parent < 0:
            pos[:, j], world_rot[:, j] = trans, rot
        else:
            pos[:, j] = pos[:, parent] + np.einsum('fij,fj->fi', world_rot[:, parent], trans)
            world_rot[:, j] = world_rot[:, parent] @ rot
    keep = [j for j, joint in enumerate(joints) if not joint['end']]
    return pos[:, keep] * scale, 1.0 / frame_time


def jitter(x, fps):
    return np.linalg.norm(x[2:] - 2 * x[1:-1] + x[:-2], axis=-1).mean() * fps * fps


def mpjpe(a, b):
    return np.linalg.norm(a - b, axis=-1).mean()


def position_lag(estimate, clean):
    n, best = len(clean), (np.inf, 0.0)
    for s in np.arange(-2.0, 4.0001, 0.05):
        src = np.arange(n) - s
        ok = (src >= 0) & (src <= n - 1)
        i0 = np.clip(np.floor(src).astype(int), 0, n - 2); f = (src - i0)[:, None, None]
        err = np.linalg.norm(estimate[ok] - (clean[i0] * (1 - f) + clean[i0 + 1] * f)[ok], axis=-1).mean()
        best = min(best, (err, s))
    return best[1]


def lagged(noisy, taps, lookahead):
    """Y[t, joint, axis, k] = noisy[t + lookahead - k] for the frames with a full window."""
    t = len(noisy)
    return np.stack([noisy[taps - 1 + lookahead - k: t - k] for k in range(taps)], axis=-1)


def noisy_of(clean, sigma, seed):
    return clean + np.random.default_rng(seed).normal(0.0, sigma, clean.shape)


def fit(clean, noisy, taps, lookahead, lam):
    y = lagged(noisy, taps, lookahead); x = clean[taps - 1:len(clean) - lookahead]
    a = y.reshape(-1, taps); d = (y[2:] - 2 * y[1:-1] + y[:-2]).reshape(-1, taps)
    return np.linalg.solve(a.T @ a + lam * (d.T @ d), a.T @ x.reshape(-1))


def score(clean, noisy, fps, h, lookahead):
    taps = len(h)
    est = lagged(noisy, taps, lookahead) @ h
    x = clean[taps - 1:len(clean) - lookahead]; raw = noisy[taps - 1:len(noisy) - lookahead]
    return {'x_less': jitter(raw, fps) / jitter(est, fps), 'noise_x_less': jitter(raw - x, fps) / jitter(est - x, fps),
            'mpjpe_mm': 1e3 * mpjpe(est, x), 'raw_mpjpe_mm': 1e3 * mpjpe(raw, x),
            'lag': position_lag(est, x) + lookahead}


def structure_function(clean, fps, max_s=1.0):
    """(lags in seconds, D) with D(k / fps) = mean over frames and joints of |x(t + k) - x(t)|^2."""
    ks = np.arange(1, int(max_s * fps) + 1)
    return ks / fps, np.array([((clean[k:] - clean[:-k]) ** 2).sum(-1).mean() for k in ks])


def design_from_structure(taus, d, fps, taps, sigma, lam):
    """The FIR (sum 1) minimising bias + noise + lam * jitter under the model D(tau), sigma."""
    def at(tau):
        tau = np.asarray(tau, float); out = np.zeros_like(tau); m = tau > 0
        out[m] = np.exp(np.interp(np.log(tau[m]), np.log(taus), np.log(d)))
        small = m & (tau < taus[0]); out[small] = d[0] * (tau[small] / taus[0]) ** 2
        return out
    dt, idx = 1.0 / fps, np.arange(taps)
    dk = at(idx * dt)
    bias = 0.5 * (dk[:, None] + dk[None, :] - at(np.abs(idx[:, None] - idx[None, :]) * dt))
    conv = np.zeros((taps + 2, taps))
    for k in range(taps):
        conv[k, k], conv[k + 1, k], conv[k + 2, k] = 1.0, -2.0, 1.0
    m = np.arange(taps + 2)
    second = -0.5 * at(np.abs(m[:, None] - m[None, :]) * dt) + 3 * sigma ** 2 * np.eye(taps + 2)
    q = np.linalg.solve(bias + 3 * sigma ** 2 * np.eye(taps) + lam * conv.T @ second @ conv, np.ones(taps))
    return q / q.sum()


def fit_model(taus, d, lengths=(0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4)):
    """Non-negative c_i (relative least squares) with D(tau) ~ sum c_i (1 - exp(-(tau / l_i)^2)):
    the exact NNLS by trying every subset (seven lengths), keeping the best non-negative solution."""
    a = np.stack([1.0 - np.exp(-(taus / l) ** 2) for l in lengths], 1) / d[:, None]
    best = (np.inf, None)
    for r in range(1, len(lengths) + 1):
        for sub in itertools.combinations(range(len(lengths)), r):
            x, *_ = np.linalg.lstsq(a[:, sub], np.ones_like(d), rcond=None)
            if np.all(x >= 0):
                c = np.zeros(len(lengths)); c[list(sub)] = x
                err = np.sum((a @ c - 1.0) ** 2)
                if err < best[0]:
                    best = (err, c)
    c = best[1]
    return list(zip(lengths, c)), np.max(np.abs(a @ c - 1.0))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('clips', nargs='+', help='BVH clips to score')
    ap.add_argument('--scale', type=float, default=0.01, help='metres per file unit (CMU: 0.056444)')
    ap.add_argument('--sigma', type=float, default=0.01, help='noise per axis, metres')
    ap.add_argument('--lookahead', type=int, default=0, help='future frames the filter may use')
    ap.add_argument('--train', help='fit on this clip (same scale) instead of on each scored clip')
    ap.add_argument('--taps', default='2,3,4,6,8,12,16,24')
    ap.add_argument('--lambdas', default=','.join(f'{v:.4g}' for v in np.logspace(-3, 3, 49)))
    ap.add_argument('--design', help='comma-separated model clips, each PATH[:SCALE] (default --scale): design from D(tau)')
    ap.add_argument('--every', type=int, default=1, help='score every N-th frame of the clips')
    ap.add_argument('--fit-model', action='store_true',
                    help='fit filter::MotionModel (Gaussian variograms) to D(tau) of the --design clips, up to 1 s')
    a = ap.parse_args()
    if a.design:
        models = []
        for entry in a.design.split(','):
            path, _, sc = entry.partition(':')
            models.append(parse_bvh(path, float(sc) if sc else a.scale))
        fns = [structure_function(c, f) for c, f in models]
        n = min(len(t) for t, _ in fns)
        taus, d = fns[0][0][:n], np.exp(np.mean([np.log(dd[:n]) for _, dd in fns], axis=0))
        if a.fit_model:
            terms, worst = fit_model(taus, d)
            print('MotionModel terms (length s, variance m^2): ' +
                  ', '.join(f'({l:g}, {c:.5g})' for l, c in terms if c > 0) + f'; largest relative error {worst:.3f}')
            return
        for path in a.clips:
            clean, fps = parse_bvh(path, a.scale)
            clean, fps = clean[::a.every], fps / a.every
            taps = max(8, int(round(0.15 * fps)))
            h = design_from_structure(taus, d, fps, taps, a.sigma, fps / 30.0)
            r = score(clean, noisy_of(clean, a.sigma, 11), fps, h, 0)
            print(f"{path.split('/')[-1]} at {fps:.0f} fps, {taps} taps, lambda {fps / 30.0:g}: jitter x{r['x_less']:.1f} less "
                  f"(noise x{r['noise_x_less']:.1f}), MPJPE {r['mpjpe_mm']:.1f} mm (raw {r['raw_mpjpe_mm']:.1f}), lag {r['lag']:+.2f} frames")
        return
    taps_list = [int(v) for v in a.taps.split(',')]; lambdas = [float(v) for v in a.lambdas.split(',')]
    if a.train is None:  # oracle: best jitter reduction with MPJPE <= raw, per tap count
        for path in a.clips:
            clean, fps = parse_bvh(path, a.scale); noisy = noisy_of(clean, a.sigma, 7)
            print(f'{path}: {len(clean)} frames at {fps:.0f} fps; clean jitter {jitter(clean, fps):.1f} m/s2, '
                  f'raw {jitter(noisy, fps):.1f}; lookahead {a.lookahead}')
            for taps in taps_list:
                if taps + a.lookahead + 3 > len(clean):
                    continue
                best = None
                for lam in lambdas:
                    r = score(clean, noisy, fps, fit(clean, noisy, taps, a.lookahead, lam), a.lookahead)
                    if r['mpjpe_mm'] <= r['raw_mpjpe_mm'] and (best is None or r['x_less'] > best['x_less']):
                        best = r
                if best:
                    print(f"  taps {taps:2d}: jitter x{best['x_less']:.2f} less (noise x{best['noise_x_less']:.2f}), "
                          f"MPJPE {best['mpjpe_mm']:.1f} mm (raw {best['raw_mpjpe_mm']:.1f}), lag {best['lag']:+.2f} frames")
        return
    train_clean, train_fps = parse_bvh(a.train, a.scale); train_noisy = noisy_of(train_clean, a.sigma, 7)
    for taps in taps_list:
        for lam in lambdas:
            h = fit(train_clean, train_noisy, taps, a.lookahead, lam)
            cells = []
            for path in a.clips:
                clean, fps = parse_bvh(path, a.scale)
                if abs(fps - train_fps) > 1e-3 * train_fps:
                    raise SystemExit(f'{path}: {fps:.3f} fps, the training clip has {train_fps:.3f}')
                r = score(clean, noisy_of(clean, a.sigma, 11), fps, h, a.lookahead)
                cells.append(f"{path.split('/')[-1]}: x{r['x_less']:.1f} (noise x{r['noise_x_less']:.1f}), "
                             f"{r['mpjpe_mm']:.1f}/{r['raw_mpjpe_mm']:.1f} mm, lag {r['lag']:+.2f}")
            print(f'taps {taps}, lambda {lam:g}: ' + ' | '.join(cells))


if __name__ == '__main__':
    main()
