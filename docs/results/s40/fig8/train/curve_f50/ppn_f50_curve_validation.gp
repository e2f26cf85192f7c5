# PPN training: held-out scenes: the data of ppn_f50_curve_validation.csv (series, x, xtick, y, err)
set title "PPN training: held-out scenes"
set xlabel "epoch"
set ylabel "value"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (1, 2, 3, 4, 5, 6, 7, 8, 9)
$s0 << EOD
1 0.213187 0
2 0.194923 0
3 0.232729 0
4 0.17515 0
5 0.202009 0
6 0.177997 0
7 0.178813 0
8 0.179094 0
EOD
$s1 << EOD
1 0.1059 0
2 0.0824 0
3 0.0471 0
4 0.1176 0
5 0.1412 0
6 0.1294 0
7 0.0706 0
8 0.0706 0
EOD
$s2 << EOD
9 0.176561 0
EOD
$s3 << EOD
9 0.1412 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "ppn_f50_curve_validation.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out mean |value - Q|", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out best push = tree's", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out mean |value - Q|", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out best push = tree's"
set terminal svg size 960,560 font "sans,11"
set output "ppn_f50_curve_validation.svg"
replot
unset output
