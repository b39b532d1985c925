# @package _global_
# size=thesis (the default): every stage at the thesis's sizes, as its own config file sets them.
