% bound.lp -- the hindsight bound as a hitting set (seeplan.planning.hitting):
% which check bases the chosen objects' true shapes decide, and (in the
% prover, at the shortest horizon) plans whose every check is decided.
% Search control, not C+ laws: no rule here changes which plans are feasible
% (checks.lp decides that, with every basis set to its truth).
%
% Input : chosen/1: an object whose true shape is known (an external in the
%                   prover, a choice in hitting.lp);
%         decided_free(B): the prior alone decides basis B (B a term
%                          unstackable(O,R,L,Rp), blocks(Bl,R), blocks(Bl,R,O,Ro,S) or
%                          overload(X,R,Y,Ry,K), named as
%                          checks.lp's externals);
%         decided_by(B,X): knowing X's true shape decides B;
%         decided_by(B,X,Y): knowing both X's and Y's does (neither alone);
%         the check atoms of checks.lp (moved/2, rot/2, onto/3; blocker/3, ori_is/3;
%         reach_blocker/4, part/4;
%         rests/5, bears/3).
% Output: decided/1; in the prover, only plans whose checks are all decided.

#program base.
decided(B) :- decided_free(B).
decided(B) :- decided_by(B,X), chosen(X).
decided(B) :- decided_by(B,X,Y), chosen(X), chosen(Y).

#program step(t).

% the plan is proven: each of its checks decided
:- carry(O,R,t), onto(L,Rp,t), not decided(unstackable(O,R,L,Rp)).
:- blocker(B,_,t), ori_is(B,Rb,t-1), not decided(blocks(B,Rb)).
:- reach_blocker(K,S,B,t), ori_is(B,Rb,t-1), part(K,O,Ro,t), may_block(Rb,Ro,S), not decided(blocks(B,Rb,O,Ro,S)).
:- rests(X,R,Y,Ry,t), bears(X,K,t), not decided(overload(X,R,Y,Ry,K)).
