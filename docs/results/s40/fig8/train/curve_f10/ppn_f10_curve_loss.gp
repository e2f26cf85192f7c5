# PPN training: loss per epoch: the data of ppn_f10_curve_loss.csv (series, x, xtick, y, err)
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
1 0.478373 0
2 0.287813 0
3 0.259235 0
4 0.222214 0
5 0.146686 0
6 0.0778837 0
7 0.0459772 0
8 0.036705 0
EOD
$s1 << EOD
1 0.220548 0
2 0.210526 0
3 0.206697 0
4 0.209468 0
5 0.223863 0
6 0.259727 0
7 0.262502 0
8 0.263444 0
EOD
$s2 << EOD
9 0.0387946 0
10 0.028016 0
EOD
$s3 << EOD
9 0.261632 0
10 0.227349 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "ppn_f10_curve_loss.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: training loss", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out loss", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: training loss", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out loss"
set terminal svg size 960,560 font "sans,11"
set output "ppn_f10_curve_loss.svg"
replot
unset output
