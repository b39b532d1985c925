# logger=csv (the default): a run's own files are its record (losses.csv, episodes.csv, config.yaml, figures/);
# nothing is written anywhere else.
kind: csv
