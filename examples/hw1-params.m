% The handout's parameter script for Simulation #1, as the course writes it
% in MATLAB: the three structures vehicle, simulation and driver.
%   vdsim convert examples/hw1-params.m > hw1.toml && vdsim run hw1.toml
% gives the run of examples/hw1-fiala.toml.

% vehicle: per wheel [lf; rf; lr; rr]
vehicle.m = 1737;                               % kg
vehicle.Ca = [180000; 180000; 216000; 216000];  % N/rad
vehicle.Cx = [40000; 40000; 40000; 40000];      % N per unit slip
vehicle.Izz = 3600;                             % kg m^2
vehicle.a = 1.168;                              % m
vehicle.b = 1.541;                              % m
vehicle.L = vehicle.a + vehicle.b;              % m
vehicle.mu_peak = 1.2;
vehicle.mu_slide = 0.8;

simulation.vmodel = {'bike'};
simulation.tmodel = {'fialalat'};
simulation.speed = 20;                          % m/s
simulation.g = 9.81;                            % m/s^2
simulation.dt = 0.001;                          % s
simulation.t_end = 3;                           % s

deg = pi/180;                                   % rad per degree
driver.steer_mode = {'step'};
driver.delta0 = 0;                              % rad
driver.deltaf = 2*deg;                          % rad
driver.steertime = 0.1;                         % s
