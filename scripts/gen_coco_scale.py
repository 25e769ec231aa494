#!/usr/bin/env python3
"""Writes a seeded COCO-scale evaluation set: ground truth and a results file.

Default: 5000 images, 20 classes, about 23,000 ground-truth boxes and about 500,000 detections (a 48 MB
results file), the size of COCO val2017 runs; what `bench/detect_eval_speed` times sarbench on.

  scripts/gen_coco_scale.py --out DIR [--images 5000] [--classes 20] [--seed 1]

writes DIR/gt.json and DIR/results.json. Detections: for every ground truth a few jittered copies with
scores that fall with the jitter, the rest background boxes with low scores, so AP is neither 0 nor 1.
Standard library only; the same seed gives the same files.
"""
import argparse
import json
import os
import random


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--images", type=int, default=5000)
    ap.add_argument("--classes", type=int, default=20)
    ap.add_argument("--boxes-per-image", type=float, default=4.6)
    ap.add_argument("--detections-per-image", type=int, default=100)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    os.makedirs(a.out, exist_ok=True)
    images, annotations, results = [], [], []
    ann_id = 1
    for i in range(1, a.images + 1):
        W, H = rng.choice([(640, 480), (640, 427), (500, 375), (480, 640)])
        images.append({"id": i, "file_name": f"{i:012d}.jpg", "width": W, "height": H})
        n = max(0, int(round(rng.gauss(a.boxes_per_image, 2.5))))
        boxes = []
        for _ in range(n):
            side = min(W, H) * (rng.random() ** 2) * 0.8 + 4
            w = side * rng.uniform(0.5, 1.5)
            h = side * rng.uniform(0.5, 1.5)
            x, y = rng.uniform(0, max(1.0, W - w)), rng.uniform(0, max(1.0, H - h))
            c = rng.randrange(1, a.classes + 1)
            b = [round(x, 2), round(y, 2), round(w, 2), round(h, 2)]
            boxes.append((c, b))
            annotations.append({"id": ann_id, "image_id": i, "category_id": c, "bbox": b,
                                "area": round(w * h, 2), "iscrowd": 1 if rng.random() < 0.01 else 0})
            ann_id += 1
        dets = []
        for c, (x, y, w, h) in boxes:
            for _ in range(rng.randint(1, 3)):
                j = rng.random() * 0.4
                dx, dy = rng.gauss(0, j * w / 2), rng.gauss(0, j * h / 2)
                dc = c if rng.random() < 0.9 else rng.randrange(1, a.classes + 1)
                dets.append((dc, [x + dx, y + dy, w * (1 + rng.gauss(0, j / 2)), h * (1 + rng.gauss(0, j / 2))],
                             max(0.0, min(1.0, 1 - j + rng.gauss(0, 0.1)))))
        while len(dets) < a.detections_per_image:
            w, h = rng.uniform(4, W / 2), rng.uniform(4, H / 2)
            dets.append((rng.randrange(1, a.classes + 1), [rng.uniform(0, W - w), rng.uniform(0, H - h), w, h],
                         rng.random() * 0.5))
        for c, (x, y, w, h), s in dets:
            results.append({"image_id": i, "category_id": c,
                            "bbox": [round(x, 3), round(y, 3), round(abs(w), 3), round(abs(h), 3)],
                            "score": round(s, 6)})
    cats = [{"id": c, "name": f"class{c}"} for c in range(1, a.classes + 1)]
    with open(os.path.join(a.out, "gt.json"), "w") as f:
        json.dump({"images": images, "annotations": annotations, "categories": cats}, f)
    with open(os.path.join(a.out, "results.json"), "w") as f:
        json.dump(results, f, separators=(",", ":"))
    print(f"{a.out}: {len(images)} images, {len(annotations)} ground-truth boxes, {len(results)} detections")


if __name__ == "__main__":
    main()
