# @package _global_
# size=quick: a stage or a sweep at reduced sizes, minutes on a 2-core CPU (what `make run` runs): 10000 samples,
# 10 SRL epochs, the t-SNE of 1500 samples. What each command sets is in conf/size/<command>/quick.yaml.
