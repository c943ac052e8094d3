"""Re-ID embedders behind one interface (:class:`~simnet.vision.embedders.base.Embedder`).

- ``color-hist`` (:mod:`.color_hist`): HSV histograms over horizontal body stripes, no weights;
- ``torch`` (:mod:`.torch_embedder`): the project's small CNN (:mod:`.cnn`) with weights
  trained by ``simnet embedder train``, or a user's TorchScript module or state dict, always
  loaded with ``weights_only=True`` (:mod:`.weights`).

:func:`~simnet.vision.embedders.factory.build_embedder` makes one from an
:class:`~simnet.vision.embedders.factory.EmbedderConfig` (the scenario / command-line form).
"""
