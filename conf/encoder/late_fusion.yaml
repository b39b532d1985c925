# Fig. 4.5: camera conv stream and lidar conv1d stream (3x3 / 3, stride 1, batch norm), each reduced to the
# state size, concatenated, one linear layer. Widths chosen for CPU speed; late_fusion_thesis has the
# public version's widths.
name: late_fusion
arch: late_fusion
