# PPN training: held-out scenes: the data of ppn_curve_validation.csv (series, x, xtick, y, err)
set title "PPN training: held-out scenes"
set xlabel "epoch"
set ylabel "value"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (1, 2, 3, 4, 5, 6, 7, 8, 9, 10)
$s0 << EOD
1 0.0532272 0
2 0.0649879 0
3 0.0586267 0
4 0.0483665 0
5 0.0508598 0
6 0.0591199 0
7 0.0710796 0
8 0.0700596 0
EOD
$s1 << EOD
1 0.1588 0
2 0.1118 0
3 0.1118 0
4 0.0941 0
5 0.1294 0
6 0.1529 0
7 0.1471 0
8 0.1235 0
EOD
$s2 << EOD
9 0.0843056 0
10 0.0781142 0
EOD
$s3 << EOD
9 0.1294 0
10 0.1235 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "ppn_curve_validation.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out mean |value - Q|", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out best push = tree's", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out mean |value - Q|", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out best push = tree's"
set terminal svg size 960,560 font "sans,11"
set output "ppn_curve_validation.svg"
replot
unset output
