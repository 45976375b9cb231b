"""Training data and models: the simulator's labelled dataset and the YOLO training
pipeline (issue 4, part A).

- :mod:`lightgrasp.data.seeds`: frame seeds, disjoint splits, shards (pure);
- :mod:`lightgrasp.data.labels`: YOLO boxes / polygons from instance masks (pure);
- :mod:`lightgrasp.data.compose`, :mod:`~lightgrasp.data.randomize`,
  :mod:`~lightgrasp.data.render`: domain-randomised frames from the simulator;
- :mod:`lightgrasp.data.layout`, :mod:`~lightgrasp.data.generate`,
  :mod:`~lightgrasp.data.sheet`: the on-disk dataset, workers, shards, merge;
- :mod:`lightgrasp.data.training`: Ultralytics training, ONNX export and the model card
  (imports ultralytics lazily: only the ``train`` extra needs it).

Nothing here is imported by the runtime; importing this package imports nothing heavy.
"""
