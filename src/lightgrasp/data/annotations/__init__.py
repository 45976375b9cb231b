"""Real frames -> labels a person corrects -> a dataset: pre-label, export, import.

- :mod:`.model`: the one in-memory form (:class:`AnnotationSet` of
  :class:`AnnotatedImage` of :class:`Annotation`: class name, xyxy pixel box, optional
  (H, W) mask, optional model score) and the mask <-> polygon helpers;
- :mod:`.rle`: COCO run-length masks (uncompressed counts and the compressed string);
- :mod:`.coco`, :mod:`.yolo`, :mod:`.labelstudio`: the files CVAT and Label Studio read
  and write, with each tool's quirks (docs/realdata.md);
- :mod:`.files`: export to a tool / read whatever a tool exported (format detected);
- :mod:`.prelabel`: the shipped detector + crop segmenter on recorded frames;
- :mod:`.todataset`: corrected labels + the recording -> a dataset folder in the layout
  of rendered ones (meta ``source: real``).
"""
