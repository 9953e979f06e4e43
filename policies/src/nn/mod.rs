//! Feed-forward networks, attention, training and ONNX export (thesis ch. 3.4.5).
