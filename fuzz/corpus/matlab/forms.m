x = [1 -2; 3]*2^-1 + deg2rad(3);
v.a = {'b'}; % c
v.s = 'it''s'
