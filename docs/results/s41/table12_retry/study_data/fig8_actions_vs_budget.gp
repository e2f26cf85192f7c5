# Actions against budget (Fig. 8): the data of fig8_actions_vs_budget.csv (series, x, xtick, y, err)
set title "Actions against budget (Fig. 8)"
set xlabel "budget (rollouts per decision)"
set ylabel "actions per retrieval"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set logscale x 2
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (10, 20, 50)
$s0 << EOD
10 2.95194805 0.149160019
20 2.52727273 0.1625739
50 2.42727273 0.088096025
EOD
$s1 << EOD
10 2.55714286 0.0993629303
20 2.56190476 0.0647598431
50 2.5 0
EOD
$s2 << EOD
50 2 0
EOD
$s3 << EOD
50 2.22 0.135995671
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%), hard", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%), hard", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%), simple", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%), simple"
set terminal svg size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.svg"
replot
unset output
