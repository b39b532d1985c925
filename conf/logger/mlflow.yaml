# logger=mlflow: each run as an MLflow run named <env>/<srl|rl>/<run>: losses per epoch or episode metrics per
# episode (metrics), its config (params, and config.yaml) and figures (artifacts). By default a local store, a
# SQLite file (MLflow 3 deprecates its ./mlruns file store); view it with
#   mlflow ui --backend-store-uri sqlite:///<out_root>/mlruns/mlflow.db
# A tracking server instead: logger.tracking_uri=http://host:5000 (it keeps the artifacts where it is set to).
kind: mlflow
tracking_uri: sqlite:///${out_root}/mlruns/mlflow.db
experiment: srl
artifact_location: ${out_root}/mlruns/artifacts   # a new experiment's figures and config, in a SQLite store only
