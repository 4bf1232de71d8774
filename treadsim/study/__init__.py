"""Parameter studies: a study file expanded into scenarios, run on Dask, collected into one labelled data set."""
