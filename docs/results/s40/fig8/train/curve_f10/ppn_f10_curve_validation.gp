# PPN training: held-out scenes: the data of ppn_f10_curve_validation.csv (series, x, xtick, y, err)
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
1 0.248407 0
2 0.236271 0
3 0.238726 0
4 0.241741 0
5 0.253906 0
6 0.279691 0
7 0.282859 0
8 0.283213 0
EOD
$s1 << EOD
1 0.0588 0
2 0.0353 0
3 0.0588 0
4 0.0235 0
5 0.0235 0
6 0.0118 0
7 0.0471 0
8 0.0353 0
EOD
$s2 << EOD
9 0.280034 0
10 0.252054 0
EOD
$s3 << EOD
9 0.0706 0
10 0.0471 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "ppn_f10_curve_validation.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out mean |value - Q|", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out best push = tree's", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out mean |value - Q|", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out best push = tree's"
set terminal svg size 960,560 font "sans,11"
set output "ppn_f10_curve_validation.svg"
replot
unset output
