# Actions per case (Fig. 6): the data of fig6_actions_per_case.csv (series, x, xtick, y, err)
set title "Actions per case (Fig. 6)"
set xlabel "case"
set ylabel "actions per retrieval"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set xrange [-0.5:21.5]
set xtics rotate by -45 ("hard/test01.txt" 0, "hard/test02.txt" 1, "hard/test03.txt" 2, "hard/test04.txt" 3, "hard/test05.txt" 4, "hard/test06.txt" 5, "hard/test07.txt" 6, "hard/test08.txt" 7, "hard/test09.txt" 8, "hard/test10.txt" 9, "hard/test11.txt" 10, "hard/test12.txt" 11, "hard/test13.txt" 12, "hard/test14.txt" 13, "hard/test15.txt" 14, "hard/test16.txt" 15, "hard/test17.txt" 16, "hard/test18.txt" 17, "hard/test19.txt" 18, "hard/test20.txt" 19, "hard/test21.txt" 20, "hard/test22.txt" 21)
$s0 << EOD
0 2.2 0.5552
1 2.2 0.5552
2 2 0
3 1 0
4 2 0
5 3 0
6 3.8 1.03868409
7 2.2 0.5552
8 2 0
9 4.4 1.1104
10 2.2 0.5552
11 5.6 1.8827748
12 3.2 0.5552
13 3.8 1.61867225
14 3 2.48433821
15 2.6 0.679978353
16 2 0
17 2 0
18 3.8 0.5552
19 2.2 0.5552
20 2.4 0.679978353
21 3.6 1.6656
EOD
$s1 << EOD
0 2 0
1 2 0
3 1 0
4 2 0
5 3 0
6 3.2 0.5552
7 2.2 0.5552
8 2 0
9 3.5 0.918564278
10 2.2 0.5552
11 5.8 2.38800549
12 3 0
13 3.4 0.679978353
14 2 0
15 2 0
16 2 0
17 2 0
18 3.6 0.679978353
19 2 0
20 2 0
21 2.4 0.679978353
EOD
$s2 << EOD
0 2 0
1 2 0
3 1 0
4 2 0
6 3 0
7 2 0
8 2 0
9 3.6 0.679978353
10 2 0
11 5 2.91149336
12 3 0
13 3 0
14 2 0
15 2 0
16 2 0
17 2 0
18 3.2 0.5552
19 2 0
20 2 0
21 2 0
EOD
$s3 << EOD
0 2 0
1 2 0
2 2 0
3 1 0
4 2 0
6 3 0
7 2 0
8 2 0
9 3 0
10 2 0
11 4 0
12 3 0
13 3 0
15 2 0
16 2 0
17 2 0
18 3 0
19 2 0
20 2 0
21 2 0
EOD
$s4 << EOD
0 2 0
1 2 0
2 2 0
3 1 0
4 2 0
6 3 0
7 2 0
8 2 0
10 2 0
11 4 0
12 3 0
13 3 0
15 2 0
16 2 0
17 2 0
18 3 0
19 2 0
20 2 0
21 2 0
EOD
$s5 << EOD
0 2 0
1 2 0
2 2 0
3 1 0
4 2 0
6 3 0
7 2 0
8 2 0
10 2 0
11 4 0
12 3 0
13 3 0
15 2 0
16 2 0
17 2 0
18 3 0
19 2 0
20 2 0
21 2 0
EOD
$s6 << EOD
0 3.2 0.5552
1 4 0
2 3 0
3 1 0
4 2 0
5 4 0
6 4 0
7 3 0
8 3 0
10 3 0
11 7 0
12 4 0
13 4 0
14 6 0
15 2 0
16 2 0
17 3 0
18 3 0
19 2 0
20 2 0
21 3 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "fig6_actions_per_case.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-10 (100%)", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-20 (100%)", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS-50 (100%)", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-10 (100%)", $s4 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-20 (100%)", $s5 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE-50 (100%)", $s6 using 1:2:3 with yerrorlines lw 2 pt 7 title "PPN (100%)"
set terminal svg size 960,560 font "sans,11"
set output "fig6_actions_per_case.svg"
replot
unset output
