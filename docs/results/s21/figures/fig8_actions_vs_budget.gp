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
10 3.3502924 0.404794628
20 3.29594771 0.383095478
50 2.94575163 0.131201062
EOD
$s1 << EOD
10 3.33666667 0.147328643
20 3.14464052 0.274065489
50 3.46666667 6.16395823e-16
EOD
$s2 << EOD
50 2.25 0
EOD
$s3 << EOD
50 2.71428571 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%), hard", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%), hard", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%), simple", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%), simple"
set terminal svg size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.svg"
replot
unset output
