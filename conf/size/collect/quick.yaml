# @package _global_
# srl collect size=quick
samples: 10000
