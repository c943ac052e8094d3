"""Training the project's re-ID CNN on ground-truth crops (``simnet embedder train``).

:mod:`.bank` collects labelled crops from MOTChallenge sequences, :mod:`.sampler` draws
P-identities x K-crops batches, :mod:`.augment` perturbs them, :mod:`.losses` holds the
batch-hard triplet loss, and :mod:`.loop` runs the optimisation.
"""
