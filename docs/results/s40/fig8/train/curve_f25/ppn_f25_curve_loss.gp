# PPN training: loss per epoch: the data of ppn_f25_curve_loss.csv (series, x, xtick, y, err)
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
1 0.332269 0
2 0.245372 0
3 0.221505 0
4 0.177359 0
5 0.131392 0
6 0.088957 0
7 0.0647525 0
8 0.0560886 0
EOD
$s1 << EOD
1 0.198902 0
2 0.193583 0
3 0.200101 0
4 0.235118 0
5 0.198876 0
6 0.191216 0
7 0.201296 0
8 0.214769 0
EOD
$s2 << EOD
9 0.0547787 0
10 0.0508158 0
EOD
$s3 << EOD
9 0.195167 0
10 0.197124 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "ppn_f25_curve_loss.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: training loss", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out loss", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: training loss", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out loss"
set terminal svg size 960,560 font "sans,11"
set output "ppn_f25_curve_loss.svg"
replot
unset output
