"""Studies at scale: plant populations, controllers from a spec, tasks on Dask, results."""
