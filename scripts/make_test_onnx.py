#!/usr/bin/env python3
"""Writes the tiny ONNX models of tests/data/onnx/ (python3-onnx from Debian; no weights to download).

  scripts/make_test_onnx.py [OUT_DIR]     (default tests/data/onnx)

- yolov5_tiny.onnx: input images [1, 3, 64, 64]; output [1, 10, 7] in YOLOv5's layout (cx, cy, w, h in
  input pixels, objectness, 2 class scores), constant rows: a confident class-0 box, a lower class-1 box,
  a weaker duplicate of the first that NMS removes, and rows below any threshold. Built as GlobalAveragePool -> Flatten -> Gemm (zero weights, the rows as
  the bias) -> Reshape, so it runs the real dnn path and its output does not depend on the image.
- detr_tiny.onnx: the same input; outputs pred_logits [1, 2, 3] (2 classes + no-object) and pred_boxes
  [1, 2, 4] (cx, cy, w, h normalised), DETR's layout.
- gridsample.onnx: one GridSample node (opset 16), an operator RT-DETR exports use and OpenCV 4.6 cannot
  import: the error path.
"""
import os
import sys

import onnx
from onnx import TensorProto, helper


def constant_head(name, rows, shape):
    """Input -> GlobalAveragePool -> Flatten -> Gemm(0 weights, bias = rows) -> Reshape(shape)."""
    flat = [v for r in rows for v in r]
    n = len(flat)
    nodes = [
        helper.make_node("GlobalAveragePool", ["images"], [name + "_gap"]),
        helper.make_node("Flatten", [name + "_gap"], [name + "_flat"], axis=1),
        helper.make_node("Gemm", [name + "_flat", name + "_w", name + "_b"], [name + "_gemm"], transB=1),
        helper.make_node("Reshape", [name + "_gemm", name + "_shape"], [name]),
    ]
    inits = [
        helper.make_tensor(name + "_w", TensorProto.FLOAT, [n, 3], [0.0] * (3 * n)),
        helper.make_tensor(name + "_b", TensorProto.FLOAT, [n], flat),
        helper.make_tensor(name + "_shape", TensorProto.INT64, [len(shape)], shape),
    ]
    return nodes, inits


def save(graph, path, opset=12):
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", opset)], producer_name="sarbench")
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, path)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "tests", "data", "onnx")
    os.makedirs(out, exist_ok=True)
    images = helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 64, 64])

    rows = [[32, 24, 16, 20, 0.9, 0.95, 0.05],   # class 0, score 0.855
            [10, 40, 8, 8, 0.8, 0.1, 0.7],       # class 1, score 0.56
            [31, 25, 16, 20, 0.8, 0.95, 0.05]]   # overlaps the first (IoU 0.80): removed by NMS
    rows += [[50, 50, 4, 4, 0.05, 0.5, 0.5]] * 7  # below 0.25; 10 rows > 7 columns, YOLOv5's layout
    nodes, inits = constant_head("output0", rows, [1, 10, 7])
    save(helper.make_graph(nodes, "yolov5_tiny", [images],
                           [helper.make_tensor_value_info("output0", TensorProto.FLOAT, [1, 10, 7])], inits),
         os.path.join(out, "yolov5_tiny.onnx"))

    logits = [[4.0, 0.0, 0.0],    # class 0 with softmax probability 0.9643
              [0.0, 0.0, 5.0]]    # no-object
    boxes = [[0.5, 0.5, 0.25, 0.5], [0.2, 0.2, 0.1, 0.1]]
    n1, i1 = constant_head("pred_logits", logits, [1, 2, 3])
    n2, i2 = constant_head("pred_boxes", boxes, [1, 2, 4])
    save(helper.make_graph(n1 + n2, "detr_tiny", [images],
                           [helper.make_tensor_value_info("pred_logits", TensorProto.FLOAT, [1, 2, 3]),
                            helper.make_tensor_value_info("pred_boxes", TensorProto.FLOAT, [1, 2, 4])], i1 + i2),
         os.path.join(out, "detr_tiny.onnx"))

    grid = helper.make_tensor("grid", TensorProto.FLOAT, [1, 4, 4, 2], [0.0] * 32)
    node = helper.make_node("GridSample", ["images", "grid"], ["sampled"], align_corners=0)
    save(helper.make_graph([node], "gridsample", [images],
                           [helper.make_tensor_value_info("sampled", TensorProto.FLOAT, [1, 3, 4, 4])], [grid]),
         os.path.join(out, "gridsample.onnx"), opset=16)
    print("wrote", out)


if __name__ == "__main__":
    main()
