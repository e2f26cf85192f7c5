# PPN training: loss per epoch: the data of ppn_f50_curve_loss.csv (series, x, xtick, y, err)
set title "PPN training: loss per epoch"
set xlabel "epoch"
set ylabel "loss"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (1, 2, 3, 4, 5, 6, 7, 8, 9)
$s0 << EOD
1 0.216437 0
2 0.185344 0
3 0.169384 0
4 0.142073 0
5 0.121745 0
6 0.101493 0
7 0.0805326 0
8 0.0690011 0
EOD
$s1 << EOD
1 0.198577 0
2 0.195888 0
3 0.231241 0
4 0.163446 0
5 0.176918 0
6 0.15625 0
7 0.163538 0
8 0.16821 0
EOD
$s2 << EOD
9 0.0665973 0
EOD
$s3 << EOD
9 0.165469 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "ppn_f50_curve_loss.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: training loss", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out loss", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: training loss", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out loss"
set terminal svg size 960,560 font "sans,11"
set output "ppn_f50_curve_loss.svg"
replot
unset output
