# An independent numpy transcription of Ultralytics' validator matching and ap_per_class (ultralytics 8.x
# utils/metrics.py). It wrote case.json: /usr/bin/python3 tests/data/ultralytics/reference.py > case.json
import numpy as np, json, sys
def box_iou(b1, b2, eps=1e-7):
    (a1, a2), (b1_, b2_) = np.split(b1[:, None], 2, 2), np.split(b2[None], 2, 2)
    inter = (np.minimum(a2, b2_) - np.maximum(a1, b1_)).clip(0).prod(2)
    return inter / ((a2 - a1).prod(2) + (b2_ - b1_).prod(2) - inter + eps)
def match(pred_cls, true_cls, iou, iouv):
    correct = np.zeros((pred_cls.shape[0], iouv.shape[0])).astype(bool)
    correct_class = true_cls[:, None] == pred_cls
    iou = iou * correct_class
    for i, t in enumerate(iouv):
        matches = np.nonzero(iou >= t)
        matches = np.array(matches).T
        if matches.shape[0]:
            if matches.shape[0] > 1:
                matches = matches[iou[matches[:, 0], matches[:, 1]].argsort(kind='stable')[::-1]]
                matches = matches[np.unique(matches[:, 1], return_index=True)[1]]
                matches = matches[np.unique(matches[:, 0], return_index=True)[1]]
            correct[matches[:, 1].astype(int), i] = True
    return correct
def smooth(y, f=0.05):
    nf = round(len(y) * f * 2) // 2 + 1
    p = np.ones(nf // 2)
    yp = np.concatenate((p * y[0], y, p * y[-1]), 0)
    return np.convolve(yp, np.ones(nf) / nf, mode="valid")
def compute_ap(recall, precision):
    mrec = np.concatenate(([0.0], recall, [1.0]))
    mpre = np.concatenate(([1.0], precision, [0.0]))
    mpre = np.flip(np.maximum.accumulate(np.flip(mpre)))
    x = np.linspace(0, 1, 101)
    return np.trapz(np.interp(x, mrec, mpre), x)
def ap_per_class(tp, conf, pred_cls, target_cls, eps=1e-16):
    i = np.argsort(-conf, kind='stable')
    tp, conf, pred_cls = tp[i], conf[i], pred_cls[i]
    unique_classes, nt = np.unique(target_cls, return_counts=True)
    nc = unique_classes.shape[0]
    x = np.linspace(0, 1, 1000)
    ap, p_curve, r_curve = np.zeros((nc, tp.shape[1])), np.zeros((nc, 1000)), np.zeros((nc, 1000))
    for ci, c in enumerate(unique_classes):
        i = pred_cls == c
        n_l = nt[ci]; n_p = i.sum()
        if n_p == 0 or n_l == 0: continue
        fpc = (1 - tp[i]).cumsum(0); tpc = tp[i].cumsum(0)
        recall = tpc / (n_l + eps)
        r_curve[ci] = np.interp(-x, -conf[i], recall[:, 0], left=0)
        precision = tpc / (tpc + fpc)
        p_curve[ci] = np.interp(-x, -conf[i], precision[:, 0], left=1)
        for j in range(tp.shape[1]):
            ap[ci, j] = compute_ap(recall[:, j], precision[:, j])
    f1_curve = 2 * p_curve * r_curve / (p_curve + r_curve + eps)
    i = smooth(f1_curve.mean(0), 0.1).argmax()
    p, r, f1 = p_curve[:, i], r_curve[:, i], f1_curve[:, i]
    return dict(p=p.mean(), r=r.mean(), f1=f1.mean(), map50=ap[:, 0].mean(), map=ap.mean(), conf=x[i],
                ap50=list(ap[:, 0]), ap=list(ap.mean(1)))
rng = np.random.default_rng(3)
iouv = np.linspace(0.5, 0.95, 10)
images = []
stats = []
tcls_all = []
for im in range(6):
    ng = rng.integers(0, 5)
    g = []
    for _ in range(ng):
        x, y = rng.uniform(0, 80, 2); w, h = rng.uniform(5, 40, 2)
        g.append([int(rng.integers(0, 3)), round(x, 2), round(y, 2), round(w, 2), round(h, 2)])
    d = []
    for gg in g:
        for _ in range(int(rng.integers(0, 3))):
            j = rng.uniform(0, 0.3)
            d.append([gg[0] if rng.random() < 0.85 else int(rng.integers(0, 3)), round(gg[1] + rng.normal(0, j * gg[3]), 2),
                      round(gg[2] + rng.normal(0, j * gg[4]), 2), round(gg[3] * (1 + rng.normal(0, j / 2)), 2),
                      round(gg[4] * (1 + rng.normal(0, j / 2)), 2), round(float(rng.uniform(0.3, 1)), 3)])
    for _ in range(int(rng.integers(0, 3))):
        d.append([int(rng.integers(0, 3)), round(rng.uniform(0, 80), 2), round(rng.uniform(0, 80), 2), 10.0, 12.0, round(float(rng.uniform(0, 0.6)), 3)])
    for dd in d: dd[3] = abs(dd[3]); dd[4] = abs(dd[4])
    images.append({"gt": g, "det": d})
    # Ultralytics sorts predictions by confidence per image (NMS output order)
    d_sorted = sorted(d, key=lambda r: -r[5])
    pc = np.array([r[0] for r in d_sorted]); conf = np.array([r[5] for r in d_sorted])
    tc = np.array([r[0] for r in g])
    if len(d_sorted) == 0:
        tcls_all += list(tc); continue
    if len(g) == 0:
        stats.append((np.zeros((len(d_sorted), 10), bool), conf, pc)); continue
    gb = np.array([[r[1], r[2], r[1] + r[3], r[2] + r[4]] for r in g]); db = np.array([[r[1], r[2], r[1] + r[3], r[2] + r[4]] for r in d_sorted])
    stats.append((match(pc, tc, box_iou(gb, db), iouv), conf, pc))
    tcls_all += list(tc)
tp = np.concatenate([s[0] for s in stats]); conf = np.concatenate([s[1] for s in stats]); pcls = np.concatenate([s[2] for s in stats])
res = ap_per_class(tp.astype(float), conf, pcls, np.array(tcls_all))
print(json.dumps({"images": images, "expected": {k: (float(v) if not isinstance(v, list) else [float(a) for a in v]) for k, v in res.items()}}))
