# PPN training: loss per epoch: the data of ppn_v6_curve_loss.csv (series, x, xtick, y, err)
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
1 0.202382 0
2 0.1764 0
3 0.147919 0
4 0.130462 0
5 0.121994 0
6 0.113822 0
7 0.105413 0
8 0.0971944 0
EOD
$s1 << EOD
1 0.193157 0
2 0.171031 0
3 0.170041 0
4 0.165308 0
5 0.17021 0
6 0.155591 0
7 0.158797 0
8 0.159049 0
EOD
$s2 << EOD
9 0.0957684 0
10 0.0889074 0
EOD
$s3 << EOD
9 0.161084 0
10 0.164024 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "ppn_v6_curve_loss.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: training loss", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 1: held-out loss", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: training loss", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "stage 2: held-out loss"
set terminal svg size 960,560 font "sans,11"
set output "ppn_v6_curve_loss.svg"
replot
unset output
