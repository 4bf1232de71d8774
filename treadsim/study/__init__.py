"""Parameter studies: a study file expanded into scenarios, run on Dask, collected into
one labelled data set (``treadsim study check|run|collect``, ``docs/study.md``)."""
