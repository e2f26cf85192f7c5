# PPN training: loss per epoch: the data of ppn_curve_loss.csv (series, x, xtick, y, err)
set title "PPN training: loss per epoch"
set xlabel "epoch"
set ylabel "loss"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (1, 2, 3, 4, 5, 6, 7, 8, 9, 10)
$s0 << EOD
1 0.00995784 0
2 0.00760793 0
3 0.00759669 0
4 0.00736706 0
5 0.0071827 0
6 0.00647839 0
7 0.00549988 0
8 0.00478894 0
EOD
$s1 << EOD
1 0.0211705 0
2 0.0217832 0
3 0.0206426 0
4 0.0211847 0
5 0.0185551 0
6 0.0156435 0
7 0.0199497 0
8 0.0199599 0
EOD
$s2 << EOD
9 0.00471213 0
10 0.00426201 0
EOD
$s3 << EOD
9 0.0255007 0
10 0.0230691 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "ppn_curve_loss.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: training loss", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out loss", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: training loss", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out loss"
set terminal svg size 960,560 font "sans,11"
set output "ppn_curve_loss.svg"
replot
unset output
